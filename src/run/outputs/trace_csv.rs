//! trace.csv: the header and the t = 0 row at the start, one row per step (columns:
//! [`crate::run::trace::header`]).

use super::RunFile;
use crate::run::files::{AtomicFile, named};
use crate::run::manifest::{FileEntry, Hashing};
use crate::run::observer::{Moment, Observer};
use crate::run::{Summary, trace};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes trace.csv's rows to `out` as the run goes.
pub struct TraceWriter<W: Write> {
    out: W,
    line: String,
}

impl<W: Write> std::fmt::Debug for TraceWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceWriter").finish_non_exhaustive()
    }
}

impl<W: Write> TraceWriter<W> {
    /// A trace written to `out`.
    pub fn new(out: W) -> Self {
        TraceWriter {
            out,
            line: String::new(),
        }
    }
}

impl<W: Write> Observer for TraceWriter<W> {
    fn start(&mut self, at: &Moment) -> std::io::Result<()> {
        writeln!(self.out, "{}", trace::header(at.world))?;
        trace::start_row(&mut self.line, at.world, at.record, at.truth);
        writeln!(self.out, "{}", self.line)
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        trace::row(&mut self.line, at.world, at.record, at.truth);
        writeln!(self.out, "{}", self.line)
    }
}

/// dir/trace.csv, streamed beside its place and put there when the run ends.
struct TraceFile(PathBuf, Option<TraceWriter<Hashing<AtomicFile>>>);

pub(super) fn open(dir: &Path) -> std::io::Result<Box<dyn RunFile>> {
    let path = dir.join(super::TRACE);
    let file = AtomicFile::create(&path)?;
    Ok(Box::new(TraceFile(
        path,
        Some(TraceWriter::new(Hashing::new(file))),
    )))
}

impl Observer for TraceFile {
    fn start(&mut self, at: &Moment) -> std::io::Result<()> {
        let r = self.1.as_mut().map_or(Ok(()), |w| w.start(at));
        r.map_err(|e| named(e, &self.0))
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        let r = self.1.as_mut().map_or(Ok(()), |w| w.step(at));
        r.map_err(|e| named(e, &self.0))
    }
}

impl RunFile for TraceFile {
    fn write(&mut self, _summary: &Summary) -> std::io::Result<FileEntry> {
        let w = self.1.take().ok_or_else(|| {
            std::io::Error::other(format!("{}: already written", self.0.display()))
        })?;
        let (file, entry) = w.out.finish();
        file.commit()?;
        Ok(entry)
    }
}
