//! A run's outputs read back for drawing: trace.csv, summary.json, playback.json and
//! events.jsonl.

use super::PlotError;
use crate::input::{MAX_PLAYBACK_BYTES, MAX_SUMMARY_BYTES};
use crate::run::trace::col;
use crate::run::{Event, EventLog, Playback, Trace, TraceError};
use std::path::{Path, PathBuf};

/// A run's outputs, read back.
#[derive(Debug, Clone)]
pub struct RunOutputs {
    /// The trace: the t = 0 row, then one row per step.
    pub trace: Trace,
    /// summary.json as JSON.
    pub summary: serde_json::Value,
    /// playback.json (link and obstacle shapes and poses), when the run wrote one.
    pub playback: Option<Playback>,
    /// events.jsonl (the run's story), when the run wrote one.
    pub events: Option<Vec<Event>>,
}

/// A run's JSON output read within `max` bytes, from a regular file only.
fn read_text(path: &Path, max: u64) -> Result<String, TraceError> {
    crate::input::read_text(path, max).map_err(|e| TraceError::Io {
        path: path.to_path_buf(),
        message: format!("cannot read: {e}"),
    })
}

fn json<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T, TraceError> {
    serde_json::from_str(text).map_err(|e| TraceError::Format {
        path: path.to_path_buf(),
        line: e.line(),
        message: format!("{e}; expected the file `clearance run` writes"),
    })
}

impl RunOutputs {
    /// Reads `DIR/trace.csv`, `DIR/summary.json` and, when present, `DIR/playback.json`
    /// and `DIR/events.jsonl` (a bad line of it is an error naming the file and line).
    pub fn read(dir: &Path) -> Result<RunOutputs, PlotError> {
        let trace = Trace::read(&dir.join("trace.csv"))?;
        let path = dir.join("summary.json");
        let summary = json(&path, &read_text(&path, MAX_SUMMARY_BYTES)?)?;
        let path = dir.join("playback.json");
        let playback = match path.exists() {
            true => Some(json(&path, &read_text(&path, MAX_PLAYBACK_BYTES)?)?),
            false => None,
        };
        let path = dir.join("events.jsonl");
        let events = match path.exists() {
            true => Some(
                EventLog::parse(&read_text(&path, crate::input::MAX_EVENTS_BYTES)?).map_err(
                    |(line, e)| TraceError::Format {
                        path: path.clone(),
                        line,
                        message: format!(
                            "not an event: {e}; expected the events.jsonl of `clearance run`"
                        ),
                    },
                )?,
            ),
            false => None,
        };
        Ok(RunOutputs {
            trace,
            summary,
            playback,
            events,
        })
    }

    /// The controller's safety margin \[m\].
    pub fn safety_margin(&self) -> Option<f64> {
        self.summary.get("safety_margin").and_then(|v| v.as_f64())
    }

    /// The run in words for a legend, "world, scheme, solver", from summary.json (the
    /// parts it names).
    pub fn describe(&self) -> String {
        ["world", "scheme", "solver"]
            .iter()
            .filter_map(|k| self.summary.get(*k).and_then(|v| v.as_str()))
            .collect::<Vec<_>>()
            .join(", ")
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

    /// Column `y` (times `scale`) over time, every row from t = 0: a measured quantity.
    pub(super) fn xy(&self, y: &str, scale: f64) -> Result<Vec<(f64, f64)>, PlotError> {
        let t = self.col(col::TIME)?;
        Ok(t.iter()
            .zip(self.col(y)?)
            .map(|(a, b)| (*a, b * scale))
            .collect())
    }

    /// As [`RunOutputs::xy`] from the first step on: a quantity of the steps' commands
    /// (objective, iterations, commanded rates), which the t = 0 row does not have.
    pub(super) fn steps_xy(&self, y: &str, scale: f64) -> Result<Vec<(f64, f64)>, PlotError> {
        let all = self.xy(y, scale)?;
        let start = |k: usize| {
            self.trace
                .text(col::STATUS)
                .is_some_and(|s| s.get(k).is_some_and(|w| w == col::START))
        };
        Ok(all
            .into_iter()
            .enumerate()
            .filter(|(k, _)| !start(*k))
            .map(|(_, p)| p)
            .collect())
    }
}
