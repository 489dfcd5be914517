//! A world file's verdict in one call: load it with `--set`-style overrides, run it on
//! the engine it names, and return the summary the simulated bodies give.

use super::{Summary, run};
use crate::world::{World, WorldError};
use std::path::Path;

/// Why [`verdict`] gave no summary: the world file was refused, or the run could not
/// finish writing (it writes nothing, so only an I/O error inside the run).
#[derive(Debug, thiserror::Error)]
pub enum VerdictError {
    /// The world file (with the overrides) was refused: file, place and what was expected
    /// (boxed: it carries the file's text for the snippet).
    #[error(transparent)]
    World(Box<WorldError>),
    /// The run stopped on an I/O error.
    #[error("the run stopped: {0}")]
    Run(#[from] std::io::Error),
}

impl From<WorldError> for VerdictError {
    fn from(e: WorldError) -> Self {
        VerdictError::World(Box::new(e))
    }
}

/// Loads `path` with `sets` (each `key.path=value`, as `--set` takes them), runs it and
/// returns its summary — `collision_free`, `task`, `min_clearance` and the rest:
///
/// ```
/// let s = clearance::verdict("worlds/crossing.toml", &["sim.engine=kinematic"])?;
/// assert!(s.collision_free);
/// # Ok::<(), clearance::run::VerdictError>(())
/// ```
pub fn verdict(path: impl AsRef<Path>, sets: &[&str]) -> Result<Summary, VerdictError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let world = World::load_with(path, &sets)?;
    Ok(run(&world, None)?)
}
