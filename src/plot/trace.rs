//! A run's `trace.csv` read back by column name.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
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

/// The columns of a trace: numbers by name, plus the text columns.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Column names in file order.
    pub names: Vec<String>,
    numbers: HashMap<String, Vec<f64>>,
    text: HashMap<String, Vec<String>>,
}

/// Columns that hold words, not numbers.
const TEXT_COLUMNS: [&str; 2] = ["status", "safe_action"];

impl Trace {
    /// Reads `trace.csv`; every non-text cell must be a number.
    pub fn read(path: &Path) -> Result<Trace, PlotError> {
        let text = std::fs::read_to_string(path).map_err(|e| PlotError::Io {
            path: path.to_path_buf(),
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, path)
    }

    /// Parses trace text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Trace, PlotError> {
        let fail = |line: usize, message: String| PlotError::Format {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text.lines();
        let header = lines
            .next()
            .ok_or_else(|| fail(1, "empty file; expected a trace.csv header".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if names.first().map(String::as_str) != Some("time") {
            return Err(fail(
                1,
                format!("first column is '{}'; expected 'time'", names[0]),
            ));
        }
        let mut trace = Trace {
            names: names.clone(),
            ..Trace::default()
        };
        for (k, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != names.len() {
                return Err(fail(
                    k + 2,
                    format!(
                        "{} cells; expected {} as in the header",
                        cells.len(),
                        names.len()
                    ),
                ));
            }
            for (name, cell) in names.iter().zip(cells) {
                if TEXT_COLUMNS.contains(&name.as_str()) {
                    trace
                        .text
                        .entry(name.clone())
                        .or_default()
                        .push(cell.to_string());
                } else {
                    let v: f64 = cell.trim().parse().map_err(|_| {
                        fail(
                            k + 2,
                            format!("column '{name}' holds '{cell}'; expected a number"),
                        )
                    })?;
                    trace.numbers.entry(name.clone()).or_default().push(v);
                }
            }
        }
        if trace.is_empty() {
            return Err(fail(2, "no rows; expected one per simulated step".into()));
        }
        Ok(trace)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.numbers.get("time").map_or(0, Vec::len)
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A numeric column, if present.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.numbers.get(name).map(Vec::as_slice)
    }

    /// A text column, if present.
    pub fn text(&self, name: &str) -> Option<&[String]> {
        self.text.get(name).map(Vec::as_slice)
    }

    /// Columns named `prefix` + an index (`q0`, `q1`, ... for prefix `q`), in file order.
    pub fn indexed(&self, prefix: &str) -> Vec<String> {
        self.names
            .iter()
            .filter(|n| {
                n.strip_prefix(prefix)
                    .is_some_and(|r| r.parse::<usize>().is_ok())
            })
            .cloned()
            .collect()
    }

    /// Columns starting with `prefix`, with the rest of the name (`clearance_O1` → `O1`).
    pub fn named(&self, prefix: &str) -> Vec<(String, String)> {
        self.names
            .iter()
            .filter_map(|n| n.strip_prefix(prefix).map(|r| (n.clone(), r.to_string())))
            .collect()
    }
}
