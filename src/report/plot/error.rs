//! Why a run's outputs could not be read or drawn.

use crate::run::TraceError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a run's outputs could not be read or drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    /// A file could not be read, or its content is not what `clearance run` writes.
    #[error(transparent)]
    Read(#[from] TraceError),
    /// plotters failed to draw.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The figure.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}
