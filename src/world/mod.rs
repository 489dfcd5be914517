//! World files: one TOML file is one scenario (robot, task, controller, obstacles,
//! expectations). Every error names the file, the line and column, and what was expected.

// World errors carry the file text for snippets; they are rare and on the input path.
#![allow(clippy::result_large_err)]

mod ctx;
mod error;
mod in_code;
mod load;
mod obstacles;
mod overrides;
mod raw;
mod start;
mod stress;
mod tables;
mod types;

pub use error::WorldError;
pub use stress::{StressMotion, StressShape, StressSpec};
pub use types::{DEFAULT_ORIENTATION_TOLERANCE, DEFAULT_TASK_TOLERANCE, Expect, Judge, World};
