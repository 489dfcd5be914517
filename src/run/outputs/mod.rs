//! A run's files, each an [`Observer`] of the run registered in [`RUN_FILES`]: trace.csv,
//! playback.json, events.jsonl and summary.json, then run.json naming them as one set
//! ([`RunManifest`]). A new output is one file here implementing [`RunFile`] and one line
//! in [`RUN_FILES`]; the folder is locked ([`FolderLock`]) while they are written.

mod events_jsonl;
mod playback_json;
mod summary_json;
mod trace_csv;

pub use playback_json::PlaybackRecorder;
pub use trace_csv::TraceWriter;

use super::events::EventLog;
use super::files::{named, remove_stale_partials};
use super::lock::{FolderLock, LockError};
use super::manifest::{FileEntry, RunManifest};
use super::observer::{Observer, run_observed, run_with};
use super::{Playback, Runner, Summary};
use crate::world::World;
use std::collections::BTreeMap;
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
    /// Puts the file in place, after every observer heard the summary; returns the
    /// length and hash of what it wrote, for run.json.
    fn write(&mut self, summary: &Summary) -> std::io::Result<FileEntry>;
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

/// Runs the world and writes every file of [`RUN_FILES`] and run.json into `dir`
/// (creating it, locked meanwhile: a second writer is refused).
pub fn run_to_dir(w: &World, dir: &Path) -> std::io::Result<Summary> {
    run_into(Runner::new(w), dir, &mut [])
}

/// As [`run_to_dir`], also returning the run's events.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/explain_cmd.rs) uses it.
#[doc(hidden)]
pub fn run_to_dir_with_events(w: &World, dir: &Path) -> std::io::Result<(Summary, EventLog)> {
    let mut events = EventLog::default();
    let s = run_into(Runner::new(w), dir, &mut [&mut events])?;
    Ok((s, events))
}

/// Runs `runner` to its end, writing every file of [`RUN_FILES`] and run.json into `dir`
/// (creating it), with the caller's `extra` observers watching too. `dir` is locked for
/// the run: a folder another process writes is refused (`WouldBlock`, naming the holder).
pub fn run_into(
    runner: Runner,
    dir: &Path,
    extra: &mut [&mut dyn Observer],
) -> std::io::Result<Summary> {
    let lock = FolderLock::acquire(dir).map_err(|e| match e {
        LockError::Held { .. } => std::io::Error::new(std::io::ErrorKind::WouldBlock, e),
        LockError::Io { source, .. } => named(source, dir),
    })?;
    Ok(run_into_locked(runner, &lock, extra)?.0)
}

/// What [`run_into_locked`] did beside the run, to show as warnings: a stale lock taken
/// over, partial files of dead processes removed.
pub type Notes = Vec<String>;

/// As [`run_into`], into the folder `lock` holds (so the caller can report a refused lock
/// as it likes); also returns the [`Notes`].
pub fn run_into_locked(
    runner: Runner,
    lock: &FolderLock,
    extra: &mut [&mut dyn Observer],
) -> std::io::Result<(Summary, Notes)> {
    let dir = lock.dir();
    let mut notes: Notes = lock.takeover_warning().into_iter().collect();
    for p in remove_stale_partials(dir)? {
        notes.push(format!(
            "removed {}, left by a process that is no longer running",
            p.display()
        ));
    }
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
    let mut entries = BTreeMap::new();
    for ((name, _), f) in RUN_FILES.iter().zip(files.iter_mut()) {
        entries.insert(name.to_string(), f.write(&s)?);
    }
    RunManifest::new(entries).write(dir)?;
    Ok((s, notes))
}
