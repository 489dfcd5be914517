//! Helpers shared by the tests: the `clearance` binary, and the bundled worlds. Each test
//! crate compiles this module and uses some of it.
#![allow(dead_code)]

use clearance::robot::Robot;
use clearance::world::World;
use std::io::Write;
use std::process::{Command, Output, Stdio};

/// The bundled PA10-7C (`urdf/pa10.urdf`).
pub(crate) fn pa10() -> Robot {
    Robot::from_urdf_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pa10.urdf"),
        None,
        None,
    )
    .expect("the bundled PA10 loads")
}

/// Runs `clearance qp --solver SOLVER` with `input` on its standard input: (stdout,
/// stderr, exit code).
pub(crate) fn clearance_qp(solver: &str, input: &str) -> (String, String, i32) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(["qp", "--solver", solver])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
        out.status.code().unwrap(),
    )
}

/// The bundled world `worlds/<name>.toml` with `sets` applied (as `--set KEY=VALUE`);
/// panics with the world's error, naming it.
pub(crate) fn world(name: &str, sets: &[&str]) -> World {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(
        format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR")),
        &sets,
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Runs the `clearance` binary from the package root, without colours.
pub(crate) fn clearance(args: &[&str]) -> Output {
    clearance_env(args, &[])
}

/// As [`clearance`], with these environment variables set (and no scheduler's variables
/// inherited from the machine running the tests).
pub(crate) fn clearance_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_clearance"));
    c.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1");
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
        "CLEARANCE_SHARD_COUNT",
    ] {
        c.env_remove(k);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}
