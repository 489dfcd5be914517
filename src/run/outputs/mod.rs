//! A run's files, each an [`Observer`] of the run registered in [`RUN_FILES`]: trace.csv,
//! playback.json, events.jsonl and summary.json (written last). A new output is one file
//! here implementing [`RunFile`] and one line in [`RUN_FILES`].

mod events_jsonl;
mod playback_json;
mod summary_json;
mod trace_csv;

pub use playback_json::PlaybackRecorder;
pub use trace_csv::TraceWriter;

use super::events::EventLog;
use super::files::named;
use super::observer::{Observer, run_observed, run_with};
use super::{Playback, Runner, Summary};
use crate::world::World;
use std::io::Write;
use std::path::Path;

/// trace.csv's name in a run folder.
pub const TRACE: &str = "trace.csv";
/// playback.json's name in a run folder.
pub const PLAYBACK: &str = "playback.json";
/// events.jsonl's name in a run folder.
pub const EVENTS: &str = "events.jsonl";
/// summary.json's name in a run folder.
pub const SUMMARY: &str = "summary.json";

/// One file of a run folder: it watches the run, and writes itself (whole or not at all)
/// once the run ended.
pub trait RunFile: Observer {
    /// Puts the file in place, after every observer heard the summary.
    fn write(&mut self, summary: &Summary) -> std::io::Result<()>;
}

/// Opens one run file in a folder.
pub type OpenRunFile = fn(&Path) -> std::io::Result<Box<dyn RunFile>>;

/// Every file a run folder holds, in the order they are put in place: (name, opener).
/// summary.json comes last, so a folder with a summary has all the others.
pub const RUN_FILES: &[(&str, OpenRunFile)] = &[
    (TRACE, trace_csv::open),
    (PLAYBACK, playback_json::open),
    (EVENTS, events_jsonl::open),
    (SUMMARY, summary_json::open),
];

/// Runs the world; writes the t = 0 row and one CSV row per step to `trace` when given.
pub fn run(w: &World, trace: Option<&mut dyn Write>) -> std::io::Result<Summary> {
    Ok(run_recorded(w, trace, false)?.0)
}

/// Runs the world, writing the trace when given, and recording the playback when asked.
pub fn run_recorded(
    w: &World,
    trace: Option<&mut dyn Write>,
    record: bool,
) -> std::io::Result<(Summary, Option<Playback>)> {
    let mut writer = trace.map(TraceWriter::new);
    let mut recorder = PlaybackRecorder::default();
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if let Some(t) = writer.as_mut() {
        observers.push(t);
    }
    if record {
        observers.push(&mut recorder);
    }
    let s = run_observed(w, &mut observers)?;
    Ok((s, recorder.playback))
}

/// Runs the world and writes every file of [`RUN_FILES`] into `dir` (creating it).
pub fn run_to_dir(w: &World, dir: &Path) -> std::io::Result<Summary> {
    run_into(Runner::new(w), dir, &mut [])
}

/// As [`run_to_dir`], also returning the run's events.
pub fn run_to_dir_with_events(w: &World, dir: &Path) -> std::io::Result<(Summary, EventLog)> {
    let mut events = EventLog::default();
    let s = run_into(Runner::new(w), dir, &mut [&mut events])?;
    Ok((s, events))
}

/// Runs `runner` to its end, writing every file of [`RUN_FILES`] into `dir` (creating
/// it), with the caller's `extra` observers watching too.
pub fn run_into(
    runner: Runner,
    dir: &Path,
    extra: &mut [&mut dyn Observer],
) -> std::io::Result<Summary> {
    std::fs::create_dir_all(dir).map_err(|e| named(e, dir))?;
    let mut files = RUN_FILES
        .iter()
        .map(|(_, open)| open(dir))
        .collect::<std::io::Result<Vec<_>>>()?;
    let s = {
        let mut observers: Vec<&mut dyn Observer> = Vec::new();
        for f in files.iter_mut() {
            observers.push(f.as_mut());
        }
        for o in extra.iter_mut() {
            observers.push(*o);
        }
        run_with(runner, &mut observers)?
    };
    for f in files.iter_mut() {
        f.write(&s)?;
    }
    Ok(s)
}
