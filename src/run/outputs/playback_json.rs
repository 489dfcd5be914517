//! playback.json: the 3D playback (every n-th frame and every touching or status-changing
//! one), recorded from the start and written when the run ends.

use super::RunFile;
use crate::run::files::write_atomic;
use crate::run::manifest::FileEntry;
use crate::run::observer::{Moment, Observer};
use crate::run::{Playback, Summary};
use std::path::{Path, PathBuf};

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
            &at.truth.exact,
            at.record,
        ));
        Ok(())
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        if let Some(p) = self.playback.as_mut() {
            p.record(&at.truth.exact, at.record);
        }
        Ok(())
    }
}

/// dir/playback.json.
struct PlaybackFile {
    path: PathBuf,
    recorder: PlaybackRecorder,
}

pub(super) fn open(dir: &Path) -> std::io::Result<Box<dyn RunFile>> {
    Ok(Box::new(PlaybackFile {
        path: dir.join(super::PLAYBACK),
        recorder: PlaybackRecorder::default(),
    }))
}

impl Observer for PlaybackFile {
    fn start(&mut self, at: &Moment) -> std::io::Result<()> {
        self.recorder.start(at)
    }

    fn step(&mut self, at: &Moment) -> std::io::Result<()> {
        self.recorder.step(at)
    }
}

impl RunFile for PlaybackFile {
    fn write(&mut self, _summary: &Summary) -> std::io::Result<FileEntry> {
        let json = serde_json::to_string(&self.recorder.playback).map_err(std::io::Error::other)?;
        write_atomic(&self.path, &json)?;
        Ok(FileEntry::of(json.as_bytes()))
    }
}
