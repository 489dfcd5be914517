//! Why a run's outputs could not be read or drawn.

use crate::run::TraceError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a run's outputs could not be read or drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A file's content is not what `clearance run` writes.
    #[error("{path}:{line}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What was expected.
        message: String,
    },
    /// plotters failed to draw.
    #[error("drawing {path}: {message}")]
    Draw {
        /// The figure.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

impl From<TraceError> for PlotError {
    fn from(e: TraceError) -> Self {
        match e {
            TraceError::Io { path, message } => PlotError::Io { path, message },
            TraceError::Format {
                path,
                line,
                message,
            } => PlotError::Format {
                path,
                line,
                message,
            },
        }
    }
}
