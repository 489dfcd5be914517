//! run.json: the manifest of a run folder, written after its other files (those of
//! [`super::RUN_FILES`]), naming the run and each file's length and FNV-1a hash — so a
//! reader can tell when they are not all of one run (two runs into one folder, or a rerun
//! stopped half-way) and refuse the mix.

use super::files::write_atomic;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The manifest's name inside a run folder.
pub const MANIFEST: &str = "run.json";

/// FNV-1a (64 bit) of `bytes`: a fingerprint, not a cryptographic hash.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    Fnv::default().update(bytes).0
}

/// FNV-1a (64 bit), fed piece by piece.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(pub u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// The hash with `bytes` appended.
    pub fn update(mut self, bytes: &[u8]) -> Self {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
        self
    }
}

/// A writer that counts and hashes what passes through it.
#[derive(Debug)]
pub struct Hashing<W> {
    inner: W,
    hash: Fnv,
    bytes: u64,
}

impl<W: Write> Hashing<W> {
    /// Hashes what is written to `inner`.
    pub fn new(inner: W) -> Self {
        Hashing {
            inner,
            hash: Fnv::default(),
            bytes: 0,
        }
    }

    /// The writer, and the entry of what was written.
    pub fn finish(self) -> (W, FileEntry) {
        (self.inner, FileEntry::of_parts(self.bytes, self.hash.0))
    }
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hash = self.hash.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// One file of a run: its length and hash.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// Length \[bytes\].
    pub bytes: u64,
    /// FNV-1a 64 of the content, 16 hex digits.
    pub fnv1a64: String,
}

impl FileEntry {
    /// The entry of `content`.
    pub fn of(content: &[u8]) -> Self {
        Self::of_parts(content.len() as u64, fnv1a64(content))
    }

    pub(super) fn of_parts(bytes: u64, hash: u64) -> Self {
        FileEntry {
            bytes,
            fnv1a64: format!("{hash:016x}"),
        }
    }
}

/// run.json.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunManifest {
    /// The run's id: when it started (UTC), and the writing process.
    pub run: String,
    /// Each file the run wrote, by name.
    pub files: BTreeMap<String, FileEntry>,
}

/// A run folder's files that are not all of one run, or a manifest that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// A file differs from what run.json records for it.
    #[error(
        "{}: not of the run {} records ({found}; expected {expected}): the folder holds files of two runs (two runs wrote into it, or a rerun stopped half-way); run again into an empty folder",
        file.display(), manifest.display()
    )]
    Mixed {
        /// The file.
        file: PathBuf,
        /// The manifest.
        manifest: PathBuf,
        /// What the file holds (its length and hash, or that it is missing).
        found: String,
        /// What run.json records.
        expected: String,
    },
    /// run.json exists but cannot be read as a manifest.
    #[error("{}: {why}; expected the run.json of `clearance run`", path.display())]
    Unreadable {
        /// The manifest.
        path: PathBuf,
        /// Why.
        why: String,
    },
}

impl RunManifest {
    /// A manifest of a run starting now in this process.
    pub fn new(files: BTreeMap<String, FileEntry>) -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        RunManifest {
            run: format!(
                "{}.{nanos:09}-pid{}",
                super::lock::utc_now().trim_end_matches('Z'),
                std::process::id()
            ),
            files,
        }
    }

    /// Writes `dir/run.json` (last, after the files it names).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let json = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        write_atomic(&dir.join(MANIFEST), json + "\n")
    }

    /// `dir/run.json`, or `None` in a folder written before runs had one.
    pub fn read(dir: &Path) -> Result<Option<Self>, ManifestError> {
        let path = dir.join(MANIFEST);
        if !path.exists() {
            return Ok(None);
        }
        let text =
            crate::input::read_text(&path, crate::input::MAX_SUMMARY_BYTES).map_err(|e| {
                ManifestError::Unreadable {
                    path: path.clone(),
                    why: e.to_string(),
                }
            })?;
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| ManifestError::Unreadable {
                path,
                why: e.to_string(),
            })
    }

    /// Checks that `content`, read from `dir/name`, is the file this manifest records.
    pub fn check(
        &self,
        dir: &Path,
        name: &str,
        content: Option<&[u8]>,
    ) -> Result<(), ManifestError> {
        let mixed = |found: String, expected: String| ManifestError::Mixed {
            file: dir.join(name),
            manifest: dir.join(MANIFEST),
            found,
            expected,
        };
        let expected = self.files.get(name);
        let describe = |e: &FileEntry| format!("{} bytes, FNV-1a {}", e.bytes, e.fnv1a64);
        match (content, expected) {
            (None, None) => Ok(()),
            (None, Some(e)) => Err(mixed("missing".into(), describe(e))),
            (Some(c), None) => Err(mixed(
                describe(&FileEntry::of(c)),
                "no such file in this run".into(),
            )),
            (Some(c), Some(e)) => {
                let got = FileEntry::of(c);
                if got == *e {
                    Ok(())
                } else {
                    Err(mixed(describe(&got), describe(e)))
                }
            }
        }
    }
}

/// Checks the files `names` of the run folder `dir` against its run.json: `Ok(None)`
/// when they are one run's, `Ok(Some(warning))` for a folder without run.json (written
/// before runs had one: nothing to check against), an error naming the first file of
/// another run.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/plot_cmd.rs, src/cli/view_cmd.rs, src/cli/explain_cmd.rs) and
// tests/sweep_folders.rs use it.
#[doc(hidden)]
pub fn check_run_files(dir: &Path, names: &[&str]) -> Result<Option<String>, ManifestError> {
    let Some(m) = RunManifest::read(dir)? else {
        return Ok(Some(format!(
            "{}: no {MANIFEST}: cannot check that its files are of one run (a folder written before runs had one)",
            dir.display()
        )));
    };
    for name in names {
        let path = dir.join(name);
        // Read whole (within the reader's cap for the kind of file): what the check sees
        // is what the command then reads.
        let cap = match *name {
            super::TRACE => crate::input::MAX_TRACE_BYTES,
            super::PLAYBACK => crate::input::MAX_PLAYBACK_BYTES,
            super::EVENTS => crate::input::MAX_EVENTS_BYTES,
            _ => crate::input::MAX_SUMMARY_BYTES,
        };
        let content = match crate::input::read_capped(&path, cap) {
            Ok(b) => Some(b),
            Err(e) if e.is_not_found() => None,
            Err(e) => {
                return Err(ManifestError::Unreadable {
                    path,
                    why: e.to_string(),
                });
            }
        };
        m.check(dir, name, content.as_deref())?;
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_of_known_strings() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
        let mut h = Hashing::new(Vec::new());
        h.write_all(b"foo").unwrap();
        h.write_all(b"bar").unwrap();
        let (v, e) = h.finish();
        assert_eq!(e, FileEntry::of(&v));
        assert_eq!(e.fnv1a64, "85944171f73967e8");
    }
}
