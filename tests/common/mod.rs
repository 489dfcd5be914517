//! Helpers shared by the command-line tests.

use std::process::{Command, Output};

/// Runs the `clearance` binary from the package root, without colours.
pub(crate) fn clearance(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .output()
        .unwrap()
}
