//! Output files written whole or not at all: beside the target, then renamed over it, so
//! a full disk or a killed run never leaves a torn summary or trace behind.

use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// `e` with the path it concerns in its message.
pub(crate) fn named(e: std::io::Error, path: &Path) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// The temporary name beside `path` (same folder, so the rename is atomic).
fn partial(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".partial-{}", std::process::id()));
    path.with_file_name(name)
}

/// Writes `bytes` to `path` atomically; errors name the path.
pub fn write_atomic(path: &Path, bytes: impl AsRef<[u8]>) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes.as_ref()).map_err(|e| named(e, path))?;
    f.commit()
}

/// A file being written beside its target; [`AtomicFile::commit`] puts it in place.
/// Dropped without a commit, the partial file is removed.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let tmp = partial(path);
        let file = std::fs::File::create(&tmp).map_err(|e| named(e, path))?;
        Ok(AtomicFile {
            target: path.to_path_buf(),
            tmp,
            out: Some(BufWriter::new(file)),
        })
    }

    /// Flushes, syncs and renames the file over its target.
    pub fn commit(self) -> std::io::Result<()> {
        self.finish(|tmp, target| std::fs::rename(tmp, target))
    }

    /// As [`AtomicFile::commit`], but never over an existing target: the file is linked
    /// into place (which fails, `AlreadyExists`, if the target exists; checked then
    /// renamed where the file system has no hard links) and its partial name removed.
    pub fn commit_new(self) -> std::io::Result<()> {
        self.finish(|tmp, target| match std::fs::hard_link(tmp, target) {
            Ok(()) => std::fs::remove_file(tmp),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(e),
            Err(_) if target.exists() => Err(std::io::ErrorKind::AlreadyExists.into()),
            Err(_) => std::fs::rename(tmp, target),
        })
    }

    /// Flushes and syncs the partial file, then `place`s it (partial, target); on any
    /// failure the partial file is removed and the error names the target.
    fn finish(
        mut self,
        place: impl FnOnce(&Path, &Path) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let target = self.target.clone();
        let out = self.out.take().expect("not yet committed");
        let done = out
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|file| file.sync_all())
            .and_then(|()| place(&self.tmp, &target));
        if done.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        done.map_err(|e| named(e, &target))
    }
}

/// Writers that seek (an MCAP writer goes back to its chunk headers).
impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.out.as_mut().expect("not yet committed").seek(pos)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.as_mut().expect("not yet committed").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.as_mut().expect("not yet committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Removes the partial files (`NAME.partial-PID`) in `dir` left by processes that are no
/// longer running (killed while writing); returns what it removed. Call it holding the
/// folder's lock. Where it cannot be told whether a process runs, nothing is removed.
pub fn remove_stale_partials(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(named(e, dir)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| named(e, dir))?;
        let name = entry.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.rsplit_once(".partial-"))
            .and_then(|(_, pid)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        if pid == std::process::id() || super::lock::pid_alive(pid) != Some(false) {
            continue;
        }
        let path = entry.path();
        if entry.file_type().is_ok_and(|t| t.is_file()) {
            std::fs::remove_file(&path).map_err(|e| named(e, &path))?;
            removed.push(path);
        }
    }
    Ok(removed)
}
