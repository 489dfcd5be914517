//! The playback and its page. Without a browser: playback.json starts with the t = 0
//! state (the arm at its initial joints) and carries margin shells that are the obstacles
//! grown by the safety margin. In headless Chromium (Debian's `chromium`; `.ci/run`
//! installs it): the page loads without errors, draws the arm, the slider moves it, a
//! contact is red, `#t=` picks the nearest frame and the readout its clearance, the
//! legend and names are there, the margin-shell toggle and point markers show.
//!
//! The browser tests are `#[ignore]`d, so that on a machine without Chromium the
//! runner counts them as ignored instead of passing them silently. Run them with
//!
//! ```sh
//! cargo test --release --test view -- --ignored      # just these (.ci/run does, with
//!                                                    # CLEARANCE_REQUIRE_BROWSER=1)
//! ```
//!
//! (`CHROMIUM=/path/to/chromium` picks another browser.) Asked for, they fail when the
//! browser is missing. Two tests that are not ignored guard the setup: under CI (`CI`
//! set, and not `false` or `0`) or with `CLEARANCE_REQUIRE_BROWSER=1` the browser must be
//! present, and with `CLEARANCE_REQUIRE_BROWSER=1` the run must include the ignored tests.

use clearance::Runner;
use clearance::physics::{ObstacleShape, POINT_RADIUS, clearances};
use clearance::run::Playback;
use clearance::run::run_to_dir;
use clearance::world::World;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The browser's path (`CHROMIUM`, else Debian's).
fn chromium_path() -> PathBuf {
    PathBuf::from(std::env::var_os("CHROMIUM").unwrap_or_else(|| "/usr/bin/chromium".into()))
}

/// The browser, for the (ignored) browser tests: these were asked for, so a missing
/// browser is a failure.
fn chromium() -> PathBuf {
    let path = chromium_path();
    assert!(
        path.exists(),
        "{} not found: install Debian's chromium (apt-get install chromium) or set CHROMIUM",
        path.display()
    );
    path
}

fn under_ci() -> bool {
    matches!(std::env::var("CI"), Ok(v) if !v.is_empty() && v != "false" && v != "0")
}

fn browser_required() -> bool {
    under_ci() || std::env::var("CLEARANCE_REQUIRE_BROWSER").is_ok_and(|v| v == "1")
}

#[test]
fn the_browser_is_present_where_required() {
    let path = chromium_path();
    if browser_required() {
        assert!(
            path.exists(),
            "{} not found, and CI or CLEARANCE_REQUIRE_BROWSER=1 asks for the browser \
             tests: install Debian's chromium (see .ci/run) or set CHROMIUM",
            path.display()
        );
    } else if !path.exists() {
        eprintln!(
            "note: {} not found; the browser tests of tests/view.rs are ignored and need it",
            path.display()
        );
    }
}

#[test]
fn where_required_the_browser_tests_are_run() {
    // the harness gets `--ignored` / `--include-ignored` after cargo's `--`
    let asked = std::env::args().any(|a| a == "--ignored" || a == "--include-ignored");
    let demanded = std::env::var("CLEARANCE_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    assert!(
        !demanded || asked,
        "CLEARANCE_REQUIRE_BROWSER=1 asks for the browser tests, but they are ignored in \
         this run: cargo test --release --test view -- --include-ignored"
    );
}

fn browser(chrome: &Path, args: &[&str], url: &str) -> std::process::Output {
    let profile = tempfile::tempdir().unwrap();
    Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1000,700",
            "--virtual-time-budget=8000",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(args)
        .arg(url)
        .output()
        .unwrap()
}

/// RGB pixels of a screenshot.
fn pixels(path: &Path) -> (usize, usize, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let step = info.color_type.samples();
    let px = buf[..info.buffer_size()]
        .chunks(step)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width as usize, info.height as usize, px)
}

fn screenshot(chrome: &Path, page: &Path, frame: &str, out: &Path) -> (usize, usize, Vec<[u8; 3]>) {
    let o = browser(
        chrome,
        &[&format!("--screenshot={}", out.display())],
        &format!("file://{}#frame={frame}", page.display()),
    );
    assert!(
        out.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    pixels(out)
}

fn world(name: &str, sets: &[&str]) -> World {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(
        format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR")),
        &sets,
    )
    .unwrap()
}

fn page_for(world_name: &str, sets: &[&str], dir: &Path) -> (PathBuf, Playback) {
    run_to_dir(&world(world_name, sets), dir).unwrap();
    let playback: Playback =
        serde_json::from_str(&std::fs::read_to_string(dir.join("playback.json")).unwrap()).unwrap();
    let page = dir.join("playback.html");
    std::fs::write(&page, clearance::report::view::html(&playback)).unwrap();
    (page, playback)
}

/// Pixels of the 3D view (above the control bar) that are not the background.
fn drawn(px: &[[u8; 3]], w: usize, h: usize) -> Vec<bool> {
    (0..w * (h - 70))
        .map(|i| {
            let p = px[i];
            let bg: [i32; 3] = [0xf4, 0xf5, 0xf7];
            (0..3).map(|k| (i32::from(p[k]) - bg[k]).abs()).sum::<i32>() > 24
        })
        .collect()
}

#[test]
#[ignore = "needs chromium: cargo test --release --test view -- --ignored"]
fn the_page_loads_draws_the_arm_and_the_slider_moves_it() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, playback) = page_for("paper_circle", &[], dir.path());
    let html = std::fs::read_to_string(&page).unwrap();
    for outside in ["src=\"http", "href=\"http", "<script src", "<link"] {
        assert!(
            !html.contains(outside),
            "the page refers outside itself: {outside}"
        );
    }
    let dom = browser(
        &chrome,
        &["--dump-dom"],
        &format!("file://{}", page.display()),
    );
    let dom = String::from_utf8_lossy(&dom.stdout);
    let body = dom
        .lines()
        .find(|l| l.contains("<body"))
        .unwrap_or_default();
    assert!(
        body.contains("data-status=\"ready\""),
        "page did not get ready: {body}"
    );
    assert!(!body.contains("data-error"), "page error: {body}");
    assert!(body.contains(&format!("data-frames=\"{}\"", playback.frames.len())));
    let (w, h, first) = screenshot(&chrome, &page, "0", &dir.path().join("first.png"));
    let (_, _, last) = screenshot(&chrome, &page, "last", &dir.path().join("last.png"));
    let (a, b) = (drawn(&first, w, h), drawn(&last, w, h));
    let filled = a.iter().filter(|v| **v).count() as f64 / a.len() as f64;
    assert!(
        filled > 0.03,
        "only {:.1} % of the view is drawn",
        100.0 * filled
    );
    let moved = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(
        moved > 500,
        "the arm did not move between the first and last frame ({moved} pixels)"
    );
}

#[test]
#[ignore = "needs chromium: cargo test --release --test view -- --ignored"]
fn a_contact_is_drawn_red() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, playback) = page_for("paper_circle", &["controller.scheme=none"], dir.path());
    let k = playback
        .frames
        .iter()
        .position(|f| !f.contacts.is_empty())
        .expect("the run without avoidance touches O1");
    let red = |px: &[[u8; 3]]| {
        px.iter()
            .filter(|p| p[0] > 170 && p[1] < 70 && p[2] < 70)
            .count()
    };
    let (_, _, touching) = screenshot(
        &chrome,
        &page,
        &format!("{k}&legend=off"),
        &dir.path().join("touch.png"),
    );
    // (the legend, hidden here, has a red swatch)
    let (_, _, before) = screenshot(
        &chrome,
        &page,
        "0&legend=off",
        &dir.path().join("before.png"),
    );
    assert!(
        red(&touching) > 300,
        "contact frame {k}: {} red pixels",
        red(&touching)
    );
    assert!(
        red(&before) < 50,
        "frame 0 without contact has {} red pixels",
        red(&before)
    );
}

#[test]
#[ignore = "needs chromium: cargo test --release --test view -- --ignored"]
fn mesh_hulls_are_drawn() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, playback) = page_for("panda_crossing", &["sim.duration=0.2"], dir.path());
    assert!(
        playback
            .links
            .iter()
            .flat_map(|l| &l.shapes)
            .all(|s| s.kind == "hull")
    );
    let dom = browser(
        &chrome,
        &["--dump-dom"],
        &format!("file://{}", page.display()),
    );
    let dom = String::from_utf8_lossy(&dom.stdout);
    let body = dom
        .lines()
        .find(|l| l.contains("<body"))
        .unwrap_or_default();
    assert!(
        body.contains("data-status=\"ready\""),
        "page not ready: {body}"
    );
    let (w, h, px) = screenshot(&chrome, &page, "0", &dir.path().join("panda.png"));
    let filled = drawn(&px, w, h).iter().filter(|v| **v).count() as f64 / (w * (h - 70)) as f64;
    // the hulls of nine links fill part of the view (a shape drawn as a point would not)
    assert!(
        filled > 0.02,
        "only {:.1} % of the view is drawn",
        100.0 * filled
    );
}

#[test]
fn the_playback_starts_at_t0_with_the_arm_at_its_initial_joints() {
    let dir = tempfile::tempdir().unwrap();
    let w = world("paper_circle", &["sim.duration=0.2"]);
    run_to_dir(&w, dir.path()).unwrap();
    let p: Playback =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("playback.json")).unwrap())
            .unwrap();
    let (f0, f1) = (&p.frames[0], &p.frames[1]);
    assert_eq!(f0.t, 0.0, "the first frame is at t = 0");
    assert!(
        (f1.t - 1.0 / Playback::FPS as f32).abs() < 1e-6,
        "then every 1/FPS: {}",
        f1.t
    );
    // forward kinematics of the world's initial joints
    let fk = w.robot.forward(&w.initial_joints);
    assert_eq!(f0.links.len(), p.links.len());
    for (view, pose) in p.links.iter().zip(&f0.links) {
        let i = w
            .robot
            .links
            .iter()
            .position(|l| l.name == view.name)
            .unwrap();
        let want = fk.links[i];
        let at = Vector3::new(pose[0], pose[1], pose[2]).cast::<f64>();
        assert!(
            (at - want.translation.vector).norm() < 1e-4,
            "{}: at {at:?}, FK {:?}",
            view.name,
            want.translation.vector
        );
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            f64::from(pose[6]),
            f64::from(pose[3]),
            f64::from(pose[4]),
            f64::from(pose[5]),
        ));
        assert!(
            q.angle_to(&want.rotation) < 1e-4,
            "{}: rotated {} rad from FK",
            view.name,
            q.angle_to(&want.rotation)
        );
    }
    let tool = fk.links[w.robot.tip()].translation.vector;
    for (what, v) in [("desired", f0.desired), ("actual", f0.actual)] {
        let v = Vector3::new(v[0], v[1], v[2]).cast::<f64>();
        assert!(
            (v - tool).norm() < 1e-4,
            "{what} at t = 0: {v:?}, FK tool {tool:?}"
        );
    }
    assert!(f0.contacts.is_empty());
    for (o, pose) in w.obstacles.iter().zip(&f0.obstacles) {
        let at = Point3::new(pose[0], pose[1], pose[2]).cast::<f64>();
        assert!((at - o.position).norm() < 1e-6, "{} at t = 0: {at}", o.name);
    }
    // the start as the library's runner measures it, and its first command
    let mut runner = Runner::new(&w);
    let start = clearances(runner.engine().shapes(), runner.measurement());
    for (j, c) in start.iter().enumerate() {
        assert!(
            (f64::from(f0.clearances[j]) - c).abs() < 1e-6,
            "obstacle {j}"
        );
    }
    let lowest = start.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((f64::from(f0.clearance) - lowest).abs() < 1e-6);
    let first = runner.control();
    assert!(
        !first.critical_points.is_empty(),
        "paper_circle starts near O2, so the first command has critical points"
    );
    assert_eq!(f0.critical.len(), first.critical_points.len());
    for (got, c) in f0.critical.iter().zip(&first.critical_points) {
        let want = [c.link_point, c.obstacle_point];
        for (k, p) in want.iter().enumerate() {
            let g = Point3::new(got[3 * k], got[3 * k + 1], got[3 * k + 2]).cast::<f64>();
            assert!((g - p).norm() < 1e-5, "critical point at t = 0: {g} vs {p}");
        }
    }
}

/// Distance from `p` (in the cuboid's frame) to a cuboid of half extents `h`.
fn cuboid_distance(h: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
    p.abs().zip_map(h, |a, b| (a - b).max(0.0)).norm()
}

#[test]
fn margin_shells_are_the_obstacles_grown_by_the_margin() {
    for name in ["two_cubes", "paper_circle"] {
        let w = world(name, &[]);
        let scene = clearance::physics::SceneShapes::new(&w.robot, &w.obstacles);
        let p = Playback::new(&w, &scene);
        let margin = w.controller.params.safety_margin;
        assert!(margin > 0.0);
        assert!(p.links.iter().all(|l| l.margin_shell.is_empty()));
        for (o, view) in w.obstacles.iter().zip(&p.obstacles) {
            let [shell] = &view.margin_shell[..] else {
                panic!("{name}/{}: one shell", o.name)
            };
            match &o.shape {
                ObstacleShape::Point => {
                    assert_eq!(view.shapes[0].kind, "point");
                    assert_eq!(shell.kind, "ball");
                    assert!((f64::from(shell.radius) - (POINT_RADIUS + margin)).abs() < 1e-6);
                }
                ObstacleShape::Ball { radius } => {
                    assert_eq!(shell.kind, "ball");
                    assert!((f64::from(shell.radius) - (radius + margin)).abs() < 1e-6);
                }
                ObstacleShape::Cuboid { half_extents } => {
                    assert_eq!(shell.kind, "hull");
                    let v = |i: u32| Vector3::from(shell.vertices[i as usize].map(f64::from));
                    // every vertex and every triangle's middle lies within 4 % inside
                    // the offset surface, none outside it
                    let mut probes: Vec<Vector3<f64>> =
                        (0..shell.vertices.len() as u32).map(v).collect();
                    probes.extend(
                        shell
                            .triangles
                            .iter()
                            .map(|t| (v(t[0]) + v(t[1]) + v(t[2])) / 3.0),
                    );
                    assert!(shell.triangles.len() >= 12);
                    for q in probes {
                        let d = cuboid_distance(half_extents, &q);
                        assert!(
                            d <= margin * (1.0 + 1e-5) && d >= 0.96 * margin,
                            "{}: a shell point {} m from the cuboid, margin {margin} m",
                            o.name,
                            d
                        );
                    }
                }
                ObstacleShape::Capsule { .. } => {}
            }
        }
    }
}

/// The page's DOM after load at `hash`: the `<body>` tag and the whole text.
fn dom_at(chrome: &Path, page: &Path, hash: &str) -> (String, String) {
    let o = browser(
        chrome,
        &["--dump-dom"],
        &format!("file://{}#{hash}", page.display()),
    );
    let dom = String::from_utf8_lossy(&o.stdout).into_owned();
    let body = dom
        .lines()
        .find(|l| l.contains("<body"))
        .unwrap_or_default()
        .to_string();
    assert!(
        body.contains("data-status=\"ready\""),
        "page not ready: {body}"
    );
    (body, dom)
}

/// The value of `data-NAME` in a `<body>` tag.
fn data_attr(body: &str, name: &str) -> String {
    let key = format!("data-{name}=\"");
    let at = body
        .find(&key)
        .unwrap_or_else(|| panic!("no {key} in {body}"))
        + key.len();
    body[at..].split('"').next().unwrap().replace("&amp;", "&")
}

/// The texts of the elements of class `class`.
fn texts_of_class(dom: &str, class: &str) -> Vec<String> {
    let key = format!("class=\"{class}\"");
    dom.match_indices(&key)
        .map(|(at, _)| {
            let rest = &dom[at..];
            let open = rest.find('>').unwrap() + 1;
            rest[open..].split('<').next().unwrap().to_string()
        })
        .collect()
}

/// The text inside the element `id` (no nested elements).
fn element_text(dom: &str, id: &str) -> String {
    let key = format!("id=\"{id}\">");
    let at = dom.find(&key).unwrap_or_else(|| panic!("no #{id}")) + key.len();
    dom[at..].split('<').next().unwrap().to_string()
}

#[test]
#[ignore = "needs chromium: cargo test --release --test view -- --ignored"]
fn t_in_the_url_picks_the_nearest_frame_and_the_page_names_and_explains_it() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, p) = page_for("paper_circle", &["sim.duration=3"], dir.path());
    let k = p.frames.len() / 2;
    let cases = [
        ("t=0".to_string(), 0),
        (format!("t={}", p.frames[k].t + 0.004), k),
        (format!("t={}", p.frames[k].t - 0.004), k),
        ("t=1e9".to_string(), p.frames.len() - 1),
        ("frame=7".to_string(), 7),
    ];
    for (hash, want) in cases {
        let (body, dom) = dom_at(&chrome, &page, &hash);
        let f = &p.frames[want];
        assert_eq!(data_attr(&body, "frame"), want.to_string(), "#{hash}");
        assert_eq!(
            data_attr(&body, "t").parse::<f32>().unwrap(),
            f.t,
            "#{hash}"
        );
        // the URL now names the frame by its time
        assert_eq!(data_attr(&body, "hash"), format!("#t={}", f.t), "#{hash}");
        let shown = element_text(&dom, "clearance");
        let metres: f32 = shown.trim_end_matches(" m").parse().unwrap();
        assert!(
            (metres - f.clearance).abs() <= 0.5e-4 + 1e-7,
            "#{hash}: readout {shown}, frame clearance {} m",
            f.clearance
        );
        if want == 0 {
            for name in [
                "legend",
                "margin shell",
                "critical point",
                "contact",
                "desired tool path",
                "actual tool",
            ] {
                assert!(dom.contains(name), "the legend lacks {name}");
            }
            assert!(dom.contains("drag: orbit"), "no orbit hint");
            let names = |v: &[clearance::run::BodyView]| -> Vec<String> {
                v.iter().map(|b| b.name.clone()).collect()
            };
            assert_eq!(texts_of_class(&dom, "label obstacle"), names(&p.obstacles));
            assert_eq!(texts_of_class(&dom, "label link"), names(&p.links));
        }
    }
}

#[test]
#[ignore = "needs chromium: cargo test --release --test view -- --ignored"]
fn the_margin_shell_toggle_changes_the_drawn_pixels() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, _) = page_for("two_cubes", &["sim.duration=0.2"], dir.path());
    let (w, h, on) = screenshot(&chrome, &page, "0", &dir.path().join("on.png"));
    let (_, _, off) = screenshot(&chrome, &page, "0&shells=off", &dir.path().join("off.png"));
    let (a, b) = (drawn(&on, w, h), drawn(&off, w, h));
    let (na, nb) = (
        a.iter().filter(|v| **v).count(),
        b.iter().filter(|v| **v).count(),
    );
    // two 4 cm cubes grown by 5 cm: the shells cover several thousand pixels more
    assert!(
        na > nb + 2000,
        "with shells {na} drawn pixels, without {nb}"
    );
    let (body, _) = dom_at(&chrome, &page, "t=0&shells=off");
    assert_eq!(data_attr(&body, "shells"), "off");
    assert_eq!(data_attr(&body, "hash"), "#t=0&shells=off");
}

#[test]
#[ignore = "needs chromium: cargo test --release --test view -- --ignored"]
fn point_obstacles_are_drawn_as_markers() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, p) = page_for("paper_circle", &["sim.duration=0.2"], dir.path());
    assert!(p.obstacles.iter().all(|o| o.shapes[0].kind == "point"));
    let (_, _, px) = screenshot(
        &chrome,
        &page,
        "0&shells=off&names=off&legend=off",
        &dir.path().join("points.png"),
    );
    // the obstacle green of the markers (0x2e8b57)
    let green = px
        .iter()
        .filter(|p| {
            (i32::from(p[0]) - 0x2e).abs()
                + (i32::from(p[1]) - 0x8b).abs()
                + (i32::from(p[2]) - 0x57).abs()
                < 40
        })
        .count();
    // two 16 px discs show about 220 such pixels; the old 8 mm spheres, shaded, none
    assert!(green > 150, "{green} marker pixels for two point obstacles");
}
