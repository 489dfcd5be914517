//! The playback and its page. Without a browser: playback.json starts with the t = 0
//! state (the arm at its initial joints) and carries margin shells that are the obstacles
//! grown by the safety margin. In headless Chromium (Debian's `chromium`; `.ci/run`
//! installs it): the page loads without errors, draws the arm, the slider moves it, a
//! contact is red, `#t=` picks the nearest frame and the readout its clearance, the
//! legend and names are there, the margin-shell toggle and point markers show, the
//! timeline under the slider has a mark per event of events.jsonl (kind, time, the
//! story's line) and a click on one moves the slider to its frame, its strip colours
//! solved and contact frames, and a page without events.jsonl works and says so.
//!
//! The browser tests run where the build found the browser (`cfg(browser)`, set by
//! build.rs from `CHROMIUM` or `/usr/bin/chromium`) and are `#[ignore]`d elsewhere, so that
//! on a machine without Chromium the runner counts them as ignored instead of passing them
//! silently. Installed later, the browser is found at the next build (build.rs watches
//! /usr/bin and `CHROMIUM`); `cargo test --release --test view -- --include-ignored`
//! asks for them regardless, and then they fail when the browser is missing. Two tests
//! guard the setup: under CI (`CI` set, and not `false` or `0`) or with
//! `CLEARANCE_REQUIRE_BROWSER=1` the browser must be present, and with
//! `CLEARANCE_REQUIRE_BROWSER=1` the browser tests must be in the run.

mod common;

use clearance::Runner;
use clearance::physics::{ObstacleShape, POINT_RADIUS, clearances};
use clearance::run::run_to_dir;
use clearance::run::{Event, EventLog, Playback, What};
use common::world;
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
    let asked =
        cfg!(browser) || std::env::args().any(|a| a == "--ignored" || a == "--include-ignored");
    let demanded = std::env::var("CLEARANCE_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    assert!(
        !demanded || asked,
        "CLEARANCE_REQUIRE_BROWSER=1 asks for the browser tests, but the build found no \
         browser and they are ignored in this run: cargo test --release --test view -- \
         --include-ignored"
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

/// Runs the world into `dir` and writes its page (with the run's events) there.
fn page_for(world_name: &str, sets: &[&str], dir: &Path) -> (PathBuf, Playback) {
    run_to_dir(&world(world_name, sets), dir).unwrap();
    let playback = read_playback(dir);
    let events = read_events(dir);
    let page = dir.join("playback.html");
    std::fs::write(
        &page,
        clearance::report::view::html(&playback, Some(&events)),
    )
    .unwrap();
    (page, playback)
}

fn read_playback(dir: &Path) -> Playback {
    serde_json::from_str(&std::fs::read_to_string(dir.join("playback.json")).unwrap()).unwrap()
}

fn read_events(dir: &Path) -> Vec<Event> {
    EventLog::parse(&std::fs::read_to_string(dir.join("events.jsonl")).unwrap()).unwrap()
}

/// Pixel rows under the 3D view: the timeline (the slider, the marks, the strip and the
/// event line: 104 px) and the control bar (44 px).
const UNDER_VIEW: usize = 148;

/// Pixels of the 3D view (above the timeline and the control bar) that are not the
/// background.
fn drawn(px: &[[u8; 3]], w: usize, h: usize) -> Vec<bool> {
    (0..w * (h - UNDER_VIEW))
        .map(|i| {
            let p = px[i];
            let bg: [i32; 3] = [0xf4, 0xf5, 0xf7];
            (0..3).map(|k| (i32::from(p[k]) - bg[k]).abs()).sum::<i32>() > 24
        })
        .collect()
}

#[test]
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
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
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
fn a_contact_is_drawn_red() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, playback) = page_for("paper_circle", &["controller.scheme=none"], dir.path());
    let k = playback
        .frames
        .iter()
        .position(|f| !f.contacts.is_empty())
        .expect("the run without avoidance touches O1");
    // in the 3D view (the timeline under it marks contacts in red too)
    let red = |(w, h, px): &(usize, usize, Vec<[u8; 3]>)| {
        px[..w * (h - UNDER_VIEW)]
            .iter()
            .filter(|p| p[0] > 170 && p[1] < 70 && p[2] < 70)
            .count()
    };
    let touching = screenshot(
        &chrome,
        &page,
        &format!("{k}&legend=off"),
        &dir.path().join("touch.png"),
    );
    // (the legend, hidden here, has a red swatch)
    let before = screenshot(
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
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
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
    let filled =
        drawn(&px, w, h).iter().filter(|v| **v).count() as f64 / (w * (h - UNDER_VIEW)) as f64;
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
    let start = clearances(runner.engine().shapes(), runner.truth());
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
                ObstacleShape::Capsule { .. } | ObstacleShape::Mesh { .. } => {}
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
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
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
        // distances in mm, to 0.01 mm
        let shown = element_text(&dom, "clearance");
        let mm: f32 = shown
            .strip_suffix(" mm")
            .unwrap_or_else(|| panic!("#{hash}: clearance '{shown}' not in mm"))
            .parse()
            .unwrap();
        assert!(
            (mm - 1e3 * f.clearance).abs() <= 0.005 + 1e-4,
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
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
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
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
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

/// The `<button class="event …">` marks of a dumped page: (attributes tag, label).
fn event_marks(dom: &str) -> Vec<(String, String)> {
    dom.match_indices("<button ")
        .map(|(at, _)| &dom[at..])
        .filter(|rest| rest[..rest.find('>').unwrap()].contains("class=\"event"))
        .map(|rest| {
            let tag = rest[..rest.find('>').unwrap()].to_string();
            let key = "<span class=\"short\">";
            let label = rest.find(key).map_or(String::new(), |i| {
                rest[i + key.len()..].split('<').next().unwrap().to_string()
            });
            (tag, label)
        })
        .collect()
}

/// The value of attribute `name` in a tag (entities `&amp;`, `&quot;`, `&lt;`, `&gt;`
/// undone).
fn attr(tag: &str, name: &str) -> String {
    let key = format!(" {name}=\"");
    let at = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    tag[at..]
        .split('"')
        .next()
        .unwrap()
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// An event's frame as the page picks it: the first at or after `t` (frame times are
/// single precision: to 1e-6 relative).
fn event_frame(p: &Playback, t: f64) -> usize {
    p.frames
        .iter()
        .position(|f| f64::from(f.t) >= t - 1e-6 * t.abs().max(1.0))
        .unwrap_or(p.frames.len() - 1)
}

#[test]
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
fn the_timeline_shows_the_events_and_a_click_on_one_moves_the_slider_there() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    // without avoidance the arm enters O1's margin and touches it
    let (page, p) = page_for("paper_circle", &["controller.scheme=none"], dir.path());
    let events = read_events(dir.path());
    assert!(
        events
            .iter()
            .any(|e| matches!(e.what, What::ContactBegin { .. }))
            && events
                .iter()
                .any(|e| matches!(e.what, What::MarginEnter { .. })),
        "{events:?}"
    );
    let (body, dom) = dom_at(&chrome, &page, "t=0");
    assert_eq!(data_attr(&body, "events"), events.len().to_string());
    // one mark per event, in order, with its kind, time, the story's line and label
    let marks = event_marks(&dom);
    assert_eq!(marks.len(), events.len(), "marks in the page");
    for (i, ((tag, label), e)) in marks.iter().zip(&events).enumerate() {
        assert_eq!(attr(tag, "data-kind"), e.what.kind(), "mark {i}");
        assert_eq!(attr(tag, "data-time").parse::<f64>().unwrap(), e.time);
        assert_eq!(attr(tag, "title"), clearance::run::describe(e).trim_start());
        assert_eq!(*label, clearance::run::short(&e.what), "mark {i}");
        assert_eq!(
            attr(tag, "data-frame"),
            event_frame(&p, e.time).to_string(),
            "mark {i} sits at the first frame at or after its time"
        );
    }
    // a click on a mark moves the slider to the event's frame: the first event, the first
    // contact, the last event
    let contact = events
        .iter()
        .position(|e| matches!(e.what, What::ContactBegin { .. }))
        .unwrap();
    for i in [0, contact, events.len() - 1] {
        let e = &events[i];
        let (body, dom) = dom_at(&chrome, &page, &format!("event={i}"));
        let k = event_frame(&p, e.time);
        assert_eq!(data_attr(&body, "event"), i.to_string());
        assert_eq!(
            data_attr(&body, "slider"),
            k.to_string(),
            "event {i}: slider"
        );
        assert_eq!(data_attr(&body, "frame"), k.to_string(), "event {i}: frame");
        let t = f64::from(p.frames[k].t);
        // frames are 1/50 s apart at most, and every touching step is one
        let off = t - e.time;
        assert!(
            (-1e-6..=1.0 / Playback::FPS + 1e-6).contains(&off),
            "event {i} at {} s, frame {k} at {t} s",
            e.time
        );
        if i == contact {
            assert!(
                off.abs() < 1e-6,
                "a contact begins on a frame: {off} s away"
            );
        }
        assert_eq!(data_attr(&body, "hash"), format!("#t={}", p.frames[k].t));
        // the page names the event and the frame's status
        assert!(
            dom.contains(&html_text(clearance::run::describe(e).trim_start())),
            "event {i}'s story line is not shown"
        );
        assert_eq!(
            element_text(&dom, "qp"),
            p.frames[k].status.replace('_', " ")
        );
        assert_eq!(element_text(&dom, "action"), p.frames[k].safe_action);
    }
    // the strip: solved frames green, contact frames red, in the timeline's band
    let (w, h, px) = screenshot(&chrome, &page, "0&legend=off", &dir.path().join("tl.png"));
    let band = &px[w * (h - UNDER_VIEW)..w * (h - 44)];
    let near = |c: [u8; 3]| {
        band.iter()
            .filter(|p| (0..3).all(|k| (i32::from(p[k]) - i32::from(c[k])).abs() < 12))
            .count()
    };
    let (solved, red) = (near([0xA1, 0xD9, 0x9B]), near([0xDD, 0x00, 0x00]));
    assert!(
        solved > 1000,
        "{solved} solved-green pixels in the timeline"
    );
    assert!(red > 20, "{red} contact-red pixels in the timeline");
}

/// `text` as the DOM dump writes it inside an element.
fn html_text(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[test]
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
fn without_events_jsonl_the_page_works_and_says_so() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    run_to_dir(&world("paper_circle", &["sim.duration=0.5"]), dir.path()).unwrap();
    let page = dir.path().join("old.html");
    let playback = read_playback(dir.path());
    std::fs::write(&page, clearance::report::view::html(&playback, None)).unwrap();
    let (body, dom) = dom_at(&chrome, &page, "frame=3");
    assert_eq!(data_attr(&body, "events"), "none");
    assert_eq!(data_attr(&body, "frame"), "3");
    assert!(event_marks(&dom).is_empty());
    assert!(
        element_text(&dom, "eventtext").starts_with("no events.jsonl in the run folder"),
        "{}",
        element_text(&dom, "eventtext")
    );
}

#[test]
fn each_frame_carries_its_steps_status_and_every_change_is_a_frame() {
    // two_cubes goes infeasible and takes safe actions
    let dir = tempfile::tempdir().unwrap();
    run_to_dir(&world("two_cubes", &["sim.engine=kinematic"]), dir.path()).unwrap();
    let p = read_playback(dir.path());
    let trace = clearance::run::Trace::read(&dir.path().join("trace.csv")).unwrap();
    let time = trace.column("time").unwrap();
    let status = trace.text("status").unwrap();
    let action = trace.text("safe_action").unwrap();
    let row = |t: f32| {
        time.iter()
            .position(|x| (*x - f64::from(t)).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no trace row at {t}"))
    };
    assert_eq!(
        (
            p.frames[0].status.as_str(),
            p.frames[0].safe_action.as_str()
        ),
        ("start", "none")
    );
    let mut kept = std::collections::BTreeSet::new();
    for f in &p.frames {
        let k = row(f.t);
        assert_eq!(
            (f.status.as_str(), f.safe_action.as_str()),
            (status[k].as_str(), action[k].as_str()),
            "frame at {} s",
            f.t
        );
        kept.insert(k);
    }
    let (mut changes, mut off_grid) = (0, 0);
    let every = (1.0 / Playback::FPS / (time[1] - time[0])).round() as usize;
    for k in 2..time.len() {
        if (&status[k], &action[k]) != (&status[k - 1], &action[k - 1]) {
            changes += 1;
            off_grid += usize::from(k % every != 0);
            assert!(kept.contains(&k), "the change at {} s is no frame", time[k]);
        }
    }
    assert!(
        changes >= 2 && off_grid > 0 && status.iter().any(|s| s == "infeasible"),
        "{changes} changes ({off_grid} between the 50/s frames): two_cubes goes \
         infeasible and back"
    );
}

#[test]
#[cfg_attr(
    not(browser),
    ignore = "needs chromium (apt-get install chromium, or CHROMIUM=path), found when the tests are built"
)]
fn the_page_has_axes_a_scale_bar_visible_critical_points_and_reads_in_mm() {
    let chrome = chromium();
    let dir = tempfile::tempdir().unwrap();
    let (page, p) = page_for("paper_circle", &["sim.duration=3"], dir.path());
    // t = 0: O1 and O2 are within the margin, 39 and 8 mm from the arm (a few pixels)
    let (body, dom) = dom_at(&chrome, &page, "t=0");
    let f = &p.frames[0];
    assert!(!f.critical.is_empty());
    assert_eq!(data_attr(&body, "critical"), f.critical.len().to_string());
    let shortest: f64 = data_attr(&body, "critical-px").parse().unwrap();
    assert!(
        shortest >= 23.5,
        "a critical point's segment is {shortest} px on screen"
    );
    // the axis triad: x, y and z as the camera sees them; the world is z-up on screen
    let triad = data_attr(&body, "triad");
    let axis = |name: &str| -> (f64, f64) {
        let part = triad
            .split(' ')
            .find_map(|a| a.strip_prefix(&format!("{name}:")))
            .unwrap_or_else(|| panic!("no {name} axis in {triad}"));
        let (x, y) = part.split_once(',').unwrap();
        (x.parse().unwrap(), y.parse().unwrap())
    };
    assert!(axis("z").1 > 0.8, "z is not up on screen: {triad}");
    let (x, y) = (axis("x"), axis("y"));
    assert!(x.0.hypot(x.1) > 0.2 && y.0.hypot(y.1) > 0.2, "{triad}");
    for name in ["x", "y", "z"] {
        assert!(
            dom.contains(&format!("data-axis=\"{name}\"")),
            "the triad does not name {name}"
        );
    }
    // the scale bar: a round length in mm, drawn 60–150 px long
    let scale = data_attr(&body, "scale");
    let (length, px) = scale.split_once(" = ").unwrap();
    let mm: f64 = length.strip_suffix(" mm").unwrap().parse().unwrap();
    let px: f64 = px.strip_suffix(" px").unwrap().parse().unwrap();
    let lead = mm / 10f64.powf(mm.log10().floor());
    assert!(
        [1.0, 2.0, 5.0].iter().any(|m| (lead - m).abs() < 1e-9),
        "{scale}: not a round length"
    );
    assert!((60.0..=150.0).contains(&px), "{scale}");
    assert_eq!(element_text(&dom, "scalelabel"), length);
    // one unit for distances: mm in the readout and the legend
    // (the panels: from the readout to the hint, not the page's scripts)
    let panels = &dom[dom.find("id=\"info\"").unwrap()..dom.find("id=\"hint\"").unwrap()];
    assert!(panels.contains("(margin 50 mm)"), "the margin not in mm");
    assert!(panels.contains("grown by the safety margin 50 mm"));
    assert!(
        !panels.contains(" m)") && !panels.contains(" m ") && !panels.contains("0.05"),
        "a distance in m: {panels}"
    );
    // the readout: the frame's solve status and safe action, critical points counted
    let plural = |n: usize| match n {
        1 => "1 critical point".to_string(),
        n => format!("{n} critical points"),
    };
    assert!(
        dom.contains(&plural(f.critical.len())),
        "{}",
        plural(f.critical.len())
    );
    assert!(dom.contains("solve status"));
    let one = p.frames.iter().position(|f| f.critical.len() == 1);
    if let Some(k) = one {
        let (_, dom) = dom_at(&chrome, &page, &format!("frame={k}"));
        assert!(
            dom.contains("1 critical point") && !dom.contains("1 critical points"),
            "frame {k}"
        );
        assert_eq!(
            element_text(&dom, "qp"),
            p.frames[k].status.replace('_', " ")
        );
        assert_eq!(element_text(&dom, "action"), p.frames[k].safe_action);
    }
}
