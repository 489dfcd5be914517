//! Helpers shared by the command-line tests.

use std::process::{Command, Output};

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
