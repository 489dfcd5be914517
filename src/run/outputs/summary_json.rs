//! summary.json: the run's [`Summary`], pretty-printed; written last, so its presence says
//! the folder's other files are complete.

use super::RunFile;
use crate::run::Summary;
use crate::run::files::write_atomic;
use crate::run::manifest::FileEntry;
use crate::run::observer::{Moment, Observer};
use std::path::{Path, PathBuf};

/// dir/summary.json.
struct SummaryFile(PathBuf);

pub(super) fn open(dir: &Path) -> std::io::Result<Box<dyn RunFile>> {
    Ok(Box::new(SummaryFile(dir.join(super::SUMMARY))))
}

impl Observer for SummaryFile {
    fn start(&mut self, _: &Moment) -> std::io::Result<()> {
        Ok(())
    }

    fn step(&mut self, _: &Moment) -> std::io::Result<()> {
        Ok(())
    }
}

impl RunFile for SummaryFile {
    fn write(&mut self, summary: &Summary) -> std::io::Result<FileEntry> {
        let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)? + "\n";
        write_atomic(&self.0, &json)?;
        Ok(FileEntry::of(json.as_bytes()))
    }
}
