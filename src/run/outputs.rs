//! A whole run and its files: trace.csv, playback.json, events.jsonl and summary.json,
//! each an [`Observer`] of the run.

use super::events::EventLog;
use super::files::{AtomicFile, named, remove_stale_partials, write_atomic};
use super::lock::{FolderLock, LockError};
use super::manifest::{FileEntry, Hashing, RunManifest};
use super::observer::{Moment, Observer, run_observed};
use super::{Playback, Summary, trace};
use crate::world::World;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// Writes trace.csv: the header and the t = 0 row at the start, one row per step.
pub struct TraceWriter<'a> {
    out: &'a mut dyn Write,
    line: String,
}

impl std::fmt::Debug for TraceWriter<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceWriter").finish_non_exhaustive()
    }
}

impl<'a> TraceWriter<'a> {
    /// A trace written to `out`.
    pub fn new(out: &'a mut dyn Write) -> Self {
        TraceWriter {
            out,
            line: String::new(),
        }
    }
}

impl Observer for TraceWriter<'_> {
    fn start(&mut self, at: &Moment) -> std::io::Result<()> {
        writeln!(self.out, "{}", trace::header(at.world))?;
        trace::start_row(&mut self.line, at.world, at.record, at.measurement);
        writeln!(self.out, "{}", self.line)
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        trace::row(&mut self.line, at.world, at.record, at.measurement);
        writeln!(self.out, "{}", self.line)
    }
}

/// Records the playback (playback.json's content) from the start on.
#[derive(Debug, Default)]
pub struct PlaybackRecorder {
    /// The playback so far (`None` before the start).
    pub playback: Option<Playback>,
}

impl Observer for PlaybackRecorder {
    fn start(&mut self, at: &Moment) -> std::io::Result<()> {
        self.playback = Some(Playback::starting(
            at.world,
            at.shapes,
            at.measurement,
            at.record,
        ));
        Ok(())
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        if let Some(p) = self.playback.as_mut() {
            p.record(at.measurement, at.record);
        }
        Ok(())
    }
}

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

/// Runs the world and writes `dir/trace.csv`, `dir/playback.json`, `dir/events.jsonl`
/// and `dir/summary.json` (creating `dir`), each whole or not at all, then `dir/run.json`
/// naming them as one set; `dir` is locked meanwhile (a second writer is refused).
pub fn run_to_dir(w: &World, dir: &Path) -> std::io::Result<Summary> {
    Ok(run_to_dir_with_events(w, dir)?.0)
}

/// As [`run_to_dir`], also returning the run's events.
pub fn run_to_dir_with_events(w: &World, dir: &Path) -> std::io::Result<(Summary, EventLog)> {
    let lock = FolderLock::acquire(dir).map_err(|e| match e {
        LockError::Held { .. } => std::io::Error::new(std::io::ErrorKind::WouldBlock, e),
        LockError::Io { source, .. } => named(source, dir),
    })?;
    let (s, events, _) = run_to_locked_dir(w, &lock)?;
    Ok((s, events))
}

/// What [`run_to_locked_dir`] did beside the run: a takeover of a stale lock, partial
/// files of dead processes removed.
pub type Notes = Vec<String>;

/// As [`run_to_dir_with_events`], into the folder `lock` holds; also returns notes to
/// show (a stale lock taken over, stale partial files removed).
pub fn run_to_locked_dir(
    w: &World,
    lock: &FolderLock,
) -> std::io::Result<(Summary, EventLog, Notes)> {
    let dir = lock.dir();
    let mut notes: Notes = lock.takeover_warning().into_iter().collect();
    for p in remove_stale_partials(dir)? {
        notes.push(format!(
            "removed {}, left by a process that is no longer running",
            p.display()
        ));
    }
    let mut files = BTreeMap::new();
    let trace_path = dir.join("trace.csv");
    let mut trace = Hashing::new(AtomicFile::create(&trace_path)?);
    let mut recorder = PlaybackRecorder::default();
    let mut events = EventLog::default();
    let s = {
        let mut writer = TraceWriter::new(&mut trace);
        run_observed(w, &mut [&mut writer, &mut recorder, &mut events])
            .map_err(|e| named(e, &trace_path))?
    };
    let (trace, entry) = trace.finish();
    trace.commit()?;
    files.insert("trace.csv".to_string(), entry);
    let mut put = |name: &str, bytes: Vec<u8>| {
        files.insert(name.to_string(), FileEntry::of(&bytes));
        write_atomic(&dir.join(name), bytes)
    };
    let json = serde_json::to_string(&recorder.playback).map_err(std::io::Error::other)?;
    put("playback.json", json.into_bytes())?;
    put("events.jsonl", events.jsonl().into_bytes())?;
    let json = serde_json::to_string_pretty(&s).map_err(std::io::Error::other)?;
    put("summary.json", (json + "\n").into_bytes())?;
    RunManifest::new(files).write(dir)?;
    Ok((s, events, notes))
}
