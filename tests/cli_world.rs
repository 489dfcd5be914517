//! `clearance check` / `run` on bad world files: exit status 2 and a message with the
//! file, line and column, and what was expected.

use std::process::Command;

fn check(text: &str) -> (i32, String) {
    let dir = tempfile::tempdir().unwrap();
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pa10.urdf");
    let text = text.replace("URDF", urdf);
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(["check", path.to_str().unwrap()])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const GOOD: &str = r#"name = "t"
[robot]
urdf = "URDF"
initial_joints = [0.0, -0.785, 0.0, 1.571, 0.0, -0.785, 0.0]
[task]
type = "hold"
duration = 1.0
[[obstacle]]
name = "b"
shape = { type = "ball", radius = 0.05 }
position = [0.5, 0.5, 0.5]
"#;

#[test]
fn a_good_world_checks_ok() {
    let (code, err) = check(GOOD);
    assert_eq!(code, 0, "{err}");
}

fn assert_bad(text: &str, line: usize, needle: &str) {
    let (code, err) = check(text);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!("bad.toml:{line}:")),
        "expected line {line}: {err}"
    );
    assert!(err.contains(needle), "expected '{needle}' in: {err}");
}

#[test]
fn negative_radius_points_at_the_radius() {
    assert_bad(
        &GOOD.replace("radius = 0.05", "radius = -0.05"),
        10,
        "radius must be a finite number > 0",
    );
}

#[test]
fn unknown_key_is_located() {
    assert_bad(
        &GOOD.replace("duration = 1.0", "duration = 1.0\nspeed = 3"),
        8,
        "unknown key `speed` in [task]",
    );
}

#[test]
fn wrong_type_is_located() {
    assert_bad(
        &GOOD.replace("duration = 1.0", "duration = \"long\""),
        7,
        "invalid type",
    );
}

#[test]
fn joint_count_mismatch_names_the_joints() {
    assert_bad(
        &GOOD.replace("0.0, -0.785, 0.0]", "0.0]"),
        4,
        "7 movable joints (S1, S2, S3, E1, E2, W1, W2)",
    );
}

#[test]
fn zero_dt_is_refused() {
    assert_bad(
        &format!("{GOOD}[sim]\ndt = 0.0\n"),
        13,
        "dt must be a finite number > 0",
    );
}

#[test]
fn zero_substeps_are_refused() {
    assert_bad(
        &format!("{GOOD}[sim]\nsubsteps = 0\n"),
        GOOD.lines().count() + 2,
        "substeps = 0; expected an integer from 1",
    );
}

#[test]
fn bad_stress_ranges_are_located() {
    let stress = "[stress]\nobstacles = [0, 2]\nradius = [0.02, 0.05]\nspeed = [0.1, 0.2]\nmotions = [\"crossing\"]\nspawn = [0.4, 0.9]\n";
    assert_bad(
        &format!("{GOOD}{stress}"),
        GOOD.lines().count() + 2,
        "stress.obstacles = [0, 2]",
    );
    let stress = stress
        .replace("[0, 2]", "[1, 2]")
        .replace("\"crossing\"", "\"teleport\"");
    assert_bad(
        &format!("{GOOD}{stress}"),
        GOOD.lines().count() + 5,
        "unknown motions entry 'teleport'",
    );
}

#[test]
fn obstacle_inside_the_arm_is_refused() {
    assert_bad(
        &GOOD.replace("[0.5, 0.5, 0.5]", "[0.0, 0.0, 0.33]"),
        11,
        "starts inside link",
    );
}

#[test]
fn unknown_shape_and_misplaced_field() {
    assert_bad(
        &GOOD.replace("type = \"ball\"", "type = \"cone\""),
        10,
        "unknown shape type 'cone'",
    );
    assert_bad(
        &GOOD.replace("type = \"hold\"", "type = \"circle\""),
        5,
        "a circle task needs `radius`",
    );
    assert_bad(
        &GOOD.replace("radius = 0.05 }", "radius = 0.05, half_height = 0.1 }"),
        10,
        "`half_height` does not apply to a ball",
    );
}

#[test]
fn missing_file_is_exit_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(["run", "no/such/world.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/world.toml"));
}

#[test]
fn a_copied_world_whose_urdf_is_not_there_says_paths_are_relative_to_it() {
    // The bundled worlds say urdf = "../urdf/pa10.urdf"; copied elsewhere, that path
    // leads nowhere, and the error says what it is relative to.
    let bundled =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml"))
            .unwrap();
    let (code, err) = check(&bundled);
    assert_eq!(code, 2, "{err}");
    let flat = err
        .replace('│', " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(flat.contains("bad.toml:5:8:"), "{flat}");
    assert!(
        flat.contains("is relative to the world file's folder"),
        "{flat}"
    );
}

#[test]
fn run_ends_with_the_commands_that_show_it_and_they_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let out_s = out.to_str().unwrap();
    let bin = env!("CARGO_BIN_EXE_clearance");
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml");
    let o = Command::new(bin)
        .args(["run", world, "--out", out_s, "--set", "sim.duration=0.5"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let last = stdout.lines().last().unwrap_or("");
    let view = format!("clearance view {out_s} ");
    let plot = format!("clearance plot {out_s} ");
    assert!(last.contains(&view) && last.contains(&plot), "{last}");
    // The printed commands do what the line says.
    let v = Command::new(bin).args(["view", out_s]).output().unwrap();
    assert_eq!(
        v.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&v.stderr)
    );
    assert!(out.join("playback.html").is_file());
    let p = Command::new(bin).args(["plot", out_s]).output().unwrap();
    assert_eq!(
        p.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&p.stderr)
    );
    for fig in ["fig5_path", "fig7_clearance", "fig9_objective"] {
        assert!(out.join(format!("{fig}.svg")).is_file(), "{fig}");
    }
}
