//! Taking a sweep folder: its lock (one owner at a time, for the sweep's life), the
//! partial files of killed writers removed, and its sweep.json written — or a resume
//! into it checked against the sweep.json already there.

use super::{SWEEP_FIELDS, SweepError, SweepIdentity};
use crate::run::{FolderLock, remove_stale_partials};
use std::path::Path;

/// A sweep folder held by this process: dropped, the folder is free again.
#[derive(Debug)]
pub struct Claim {
    /// The folder's lock.
    pub lock: FolderLock,
    /// What was found and done on taking it: a stale lock taken over, partial files of
    /// dead processes removed.
    pub notes: Vec<String>,
}

fn take(dir: &Path) -> Result<Claim, SweepError> {
    let lock = FolderLock::acquire(dir)?;
    let mut notes: Vec<String> = lock.takeover_warning().into_iter().collect();
    let removed = remove_stale_partials(dir).map_err(|source| SweepError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    for p in removed {
        notes.push(format!(
            "removed {}, left by a process that is no longer running",
            p.display()
        ));
    }
    Ok(Claim { lock, notes })
}

/// Takes the folder of one variant (or of a sweep without `--vary`): refuses a folder
/// that already has runs unless `resume`, and a resume into another sweep's folder,
/// naming the first field of sweep.json that differs; then writes `identity`.
pub fn claim(dir: &Path, identity: &SweepIdentity, resume: bool) -> Result<Claim, SweepError> {
    let claim = take(dir)?;
    let runs = dir.join("runs.jsonl");
    if !resume && runs.exists() {
        return Err(SweepError::AlreadyRun { runs });
    }
    let path = dir.join("sweep.json");
    if resume && path.exists() {
        let before = SweepIdentity::read(dir)?;
        let mut fields = SWEEP_FIELDS.to_vec();
        fields.push("shard");
        if let Some(d) = before.differing(identity, &fields) {
            return Err(SweepError::OtherSweep {
                path,
                field: d.field,
                before: d.first,
                now: d.second,
            });
        }
    }
    identity.write(dir)?;
    Ok(claim)
}

/// Takes the top folder of a `--vary` sweep, whose sweep.json names the whole sweep:
/// one already there is refused unless `resume` and it is the same sweep.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub fn claim_top(dir: &Path, identity: &SweepIdentity, resume: bool) -> Result<Claim, SweepError> {
    let claim = take(dir)?;
    let path = dir.join("sweep.json");
    if path.exists() {
        let before = SweepIdentity::read(dir)?;
        let mut fields = SWEEP_FIELDS.to_vec();
        fields.push("shard");
        if !resume || before.differing(identity, &fields).is_some() {
            return Err(SweepError::OtherTop {
                path,
                before: before.to_line(),
                now: identity.to_line(),
            });
        }
    }
    identity.write(dir)?;
    Ok(claim)
}
