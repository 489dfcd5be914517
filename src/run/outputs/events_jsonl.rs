//! events.jsonl: the run's events (margins entered and left, contacts, lost and regained
//! solves and task, joint limits), one JSON object a line ([`crate::run::EventLog`]).

use super::RunFile;
use crate::run::files::write_atomic;
use crate::run::manifest::FileEntry;
use crate::run::observer::{Moment, Observer};
use crate::run::{EventLog, Summary};
use std::path::{Path, PathBuf};

/// dir/events.jsonl.
struct EventsFile {
    path: PathBuf,
    log: EventLog,
}

pub(super) fn open(dir: &Path) -> std::io::Result<Box<dyn RunFile>> {
    Ok(Box::new(EventsFile {
        path: dir.join(super::EVENTS),
        log: EventLog::default(),
    }))
}

impl Observer for EventsFile {
    fn start(&mut self, at: &Moment) -> std::io::Result<()> {
        self.log.start(at)
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        self.log.step(at)
    }

    fn finish(&mut self, summary: &Summary) -> std::io::Result<()> {
        self.log.finish(summary)
    }
}

impl RunFile for EventsFile {
    fn write(&mut self, _summary: &Summary) -> std::io::Result<FileEntry> {
        let jsonl = self.log.jsonl();
        write_atomic(&self.path, &jsonl)?;
        Ok(FileEntry::of(jsonl.as_bytes()))
    }
}
