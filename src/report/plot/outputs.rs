//! A run's outputs read back for drawing: trace.csv and summary.json.

use super::PlotError;
use crate::run::trace::col;
use crate::run::{Trace, TraceError};
use std::path::{Path, PathBuf};

/// A run's outputs, read back.
#[derive(Debug, Clone)]
pub struct RunOutputs {
    /// The per-step trace.
    pub trace: Trace,
    /// summary.json as JSON.
    pub summary: serde_json::Value,
}

impl RunOutputs {
    /// Reads `DIR/trace.csv` and `DIR/summary.json`.
    pub fn read(dir: &Path) -> Result<RunOutputs, PlotError> {
        let trace = Trace::read(&dir.join("trace.csv"))?;
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path).map_err(|e| TraceError::Io {
            path: path.clone(),
            message: format!("cannot read: {e}"),
        })?;
        let summary = serde_json::from_str(&text).map_err(|e| TraceError::Format {
            path: path.clone(),
            line: e.line(),
            message: format!("{e}; expected the summary.json of `clearance run`"),
        })?;
        Ok(RunOutputs { trace, summary })
    }

    /// The controller's safety margin [m].
    pub fn safety_margin(&self) -> Option<f64> {
        self.summary.get("safety_margin").and_then(|v| v.as_f64())
    }

    pub(super) fn col(&self, name: &str) -> Result<&[f64], PlotError> {
        self.trace.column(name).ok_or_else(|| {
            TraceError::Format {
                path: PathBuf::from("trace.csv"),
                line: 1,
                message: format!("no column '{name}'; expected the trace.csv of `clearance run`"),
            }
            .into()
        })
    }

    pub(super) fn xy(&self, y: &str, scale: f64) -> Result<Vec<(f64, f64)>, PlotError> {
        let t = self.col(col::TIME)?;
        Ok(t.iter()
            .zip(self.col(y)?)
            .map(|(a, b)| (*a, b * scale))
            .collect())
    }
}
