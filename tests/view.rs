//! The playback page in headless Chromium (Debian's `chromium`; `.ci/run` installs it):
//! it loads without errors, draws the arm, the slider moves it, and a contact is red.
//!
//! The three browser tests are `#[ignore]`d, so that on a machine without Chromium the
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

use clearance::run::Playback;
use clearance::run::run_to_dir;
use clearance::world::World;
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

fn page_for(world: &str, sets: &[&str], dir: &Path) -> (PathBuf, Playback) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let w = World::load_with(
        format!("{}/worlds/{world}.toml", env!("CARGO_MANIFEST_DIR")),
        &sets,
    )
    .unwrap();
    run_to_dir(&w, dir).unwrap();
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
        &k.to_string(),
        &dir.path().join("touch.png"),
    );
    let (_, _, before) = screenshot(&chrome, &page, "0", &dir.path().join("before.png"));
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
