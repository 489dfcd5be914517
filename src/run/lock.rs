//! One owner at a time for an output folder: an exclusive lock on `DIR/clearance.lock`,
//! held while a run, a sweep or a report writes there. The lock file names its holder
//! (pid, command, start time) so a refused second writer can say who holds the folder;
//! the operating system drops the lock when the holder exits, however it ends, and the
//! next owner warns that it took over a folder whose last owner did not release it.

use super::files::named;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The lock file's name inside the folder it guards.
// Hidden from the docs (not library API): outside its module only tests/sweep_folders.rs
// uses it.
#[doc(hidden)]
pub const LOCK_FILE: &str = "clearance.lock";

/// Who holds (or last held) a folder: the content of its lock file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Holder {
    /// The holder's process id.
    pub pid: u32,
    /// Its command line.
    pub command: String,
    /// When it took the lock (UTC, `YYYY-MM-DDTHH:MM:SSZ`).
    pub started: String,
}

impl Holder {
    /// This process, now.
    pub fn this_process() -> Self {
        let mut command: String = std::env::args().collect::<Vec<_>>().join(" ");
        if command.len() > 500 {
            let mut cut = 500;
            while !command.is_char_boundary(cut) {
                cut -= 1;
            }
            command.truncate(cut);
            command.push('…');
        }
        Holder {
            pid: std::process::id(),
            command,
            started: utc_now(),
        }
    }
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "pid {} (`{}`, started {})",
            self.pid, self.command, self.started
        )
    }
}

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the folder.
    #[error(
        "{}: the folder is in use by {}; expected one writer at a time: wait for it to finish, or choose another --out",
        dir.display(),
        holder.as_ref().map_or("another process (it has not yet written its name)".to_string(), |h| h.to_string())
    )]
    Held {
        /// The folder.
        dir: PathBuf,
        /// Its holder, as its lock file names it.
        holder: Option<Holder>,
    },
    /// The folder or its lock file could not be created, opened or locked.
    #[error("{}: cannot lock the folder: {source}", path.display())]
    Io {
        /// The lock file (or folder).
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
}

/// An exclusive hold on an output folder, released when dropped (or when the process
/// ends, however it ends).
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    dir: PathBuf,
    /// The previous holder, when it ended without releasing the folder (killed, or
    /// crashed): its lock file still named it.
    pub took_over: Option<Holder>,
}

/// Whether process `pid` is alive (`None` where this cannot be told).
pub fn pid_alive(pid: u32) -> Option<bool> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return None;
    }
    Some(proc.join(pid.to_string()).exists())
}

fn read_holder(file: &mut File) -> Option<Holder> {
    let mut text = String::new();
    file.seek(SeekFrom::Start(0)).ok()?;
    file.take(64 * 1024).read_to_string(&mut text).ok()?;
    serde_json::from_str(text.trim()).ok()
}

impl FolderLock {
    /// Locks `dir` (creating it) for this process, or says who holds it.
    pub fn acquire(dir: &Path) -> Result<FolderLock, LockError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| LockError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io(&path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                // The holder writes its name just after locking: give it a moment.
                let mut holder = read_holder(&mut file);
                for _ in 0..10 {
                    if holder.is_some() {
                        break;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(20));
                    holder = read_holder(&mut file);
                }
                return Err(LockError::Held {
                    dir: dir.to_path_buf(),
                    holder,
                });
            }
            Err(TryLockError::Error(e)) => return Err(io(&path)(e)),
        }
        let took_over = read_holder(&mut file);
        let me = serde_json::to_string(&Holder::this_process()).expect("a holder serializes");
        file.set_len(0)
            .and_then(|()| file.seek(SeekFrom::Start(0)).map(drop))
            .and_then(|()| file.write_all(format!("{me}\n").as_bytes()))
            .and_then(|()| file.flush())
            .map_err(|e| io(&path)(named(e, &path)))?;
        Ok(FolderLock {
            file,
            dir: dir.to_path_buf(),
            took_over,
        })
    }

    /// The folder held.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// A warning to print when the folder was taken over from a holder that did not
    /// release it.
    pub fn takeover_warning(&self) -> Option<String> {
        let h = self.took_over.as_ref()?;
        let why = match pid_alive(h.pid) {
            Some(false) => "that process is no longer running",
            _ => "that process no longer holds it",
        };
        Some(format!(
            "{}: took over the lock left by {h}: {why}; its partial files are removed, a sweep's runs.jsonl is resumed as it stands",
            self.dir.display()
        ))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Released cleanly: the lock file names no one. (Closing the file unlocks it.)
        let _ = self.file.set_len(0);
        let _ = self.file.unlock();
    }
}

/// Now, in UTC, as `YYYY-MM-DDTHH:MM:SSZ`.
pub(super) fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc(secs)
}

/// Seconds since 1970 as `YYYY-MM-DDTHH:MM:SSZ` (the civil calendar from days).
fn utc(secs: u64) -> String {
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Howard Hinnant's civil_from_days, for days since 1970-01-01.
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc(1_798_175_473), "2026-12-25T05:11:13Z");
    }

    #[test]
    fn a_second_lock_is_refused_naming_the_holder_and_a_released_one_is_free() {
        let dir = tempfile::tempdir().unwrap();
        let first = FolderLock::acquire(dir.path()).unwrap();
        assert!(first.took_over.is_none());
        match FolderLock::acquire(dir.path()) {
            Err(LockError::Held {
                holder: Some(h), ..
            }) => assert_eq!(h.pid, std::process::id()),
            other => panic!("{other:?}"),
        }
        drop(first);
        let again = FolderLock::acquire(dir.path()).unwrap();
        assert!(again.took_over.is_none(), "released cleanly");
    }

    #[test]
    fn a_lock_left_by_a_dead_process_is_taken_over_with_a_warning() {
        let dir = tempfile::tempdir().unwrap();
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let left = Holder {
            pid: dead,
            command: "clearance stress w.toml".into(),
            started: "2026-01-01T00:00:00Z".into(),
        };
        std::fs::write(
            dir.path().join(LOCK_FILE),
            serde_json::to_string(&left).unwrap(),
        )
        .unwrap();
        let lock = FolderLock::acquire(dir.path()).unwrap();
        assert_eq!(lock.took_over.as_ref(), Some(&left));
        let w = lock.takeover_warning().unwrap();
        assert!(w.contains(&format!("pid {dead}")), "{w}");
        assert!(w.contains("no longer running"), "{w}");
    }
}
