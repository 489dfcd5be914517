//! A whole run and its files: trace.csv, summary.json and playback.json.

use super::files::{AtomicFile, named, write_atomic};
use super::{Playback, Runner, Summary, trace};
use crate::world::World;
use std::io::Write;
use std::path::Path;

/// Runs the world; writes the t = 0 row and one CSV row per step to `trace` when given.
pub fn run(w: &World, trace: Option<&mut dyn Write>) -> std::io::Result<Summary> {
    Ok(run_recorded(w, trace, false)?.0)
}

/// Runs the world, writing the trace when given, and recording the playback when asked.
pub fn run_recorded(
    w: &World,
    mut trace: Option<&mut dyn Write>,
    record: bool,
) -> std::io::Result<(Summary, Option<Playback>)> {
    let mut runner = Runner::new(w);
    let mut line = String::new();
    let start = runner.start_record();
    if let Some(t) = trace.as_mut() {
        writeln!(t, "{}", trace::header(w))?;
        trace::start_row(&mut line, w, &start, runner.measurement());
        writeln!(t, "{line}")?;
    }
    let mut playback = record
        .then(|| Playback::starting(w, runner.engine().shapes(), runner.measurement(), &start));
    while !runner.finished() {
        let r = runner.step();
        if runner.diverged() {
            break;
        }
        if let Some(tr) = trace.as_mut() {
            trace::row(&mut line, w, &r, runner.measurement());
            writeln!(tr, "{line}")?;
        }
        if let Some(p) = playback.as_mut() {
            p.record(runner.measurement(), &r);
        }
    }
    Ok((runner.finish(), playback))
}

/// Runs the world and writes `dir/trace.csv`, `dir/summary.json` and
/// `dir/playback.json` (creating `dir`), each whole or not at all.
pub fn run_to_dir(w: &World, dir: &Path) -> std::io::Result<Summary> {
    std::fs::create_dir_all(dir).map_err(|e| named(e, dir))?;
    let trace_path = dir.join("trace.csv");
    let mut trace = AtomicFile::create(&trace_path)?;
    let (s, playback) =
        run_recorded(w, Some(&mut trace), true).map_err(|e| named(e, &trace_path))?;
    trace.commit()?;
    let json = serde_json::to_string(&playback).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("playback.json"), json)?;
    let json = serde_json::to_string_pretty(&s).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), json + "\n")?;
    Ok(s)
}
