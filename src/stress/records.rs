//! Reading `runs.jsonl` back: every record, each bad line noted and skipped.

use super::RunRecord;
use std::collections::BTreeSet;
use std::path::Path;

/// Seeds already recorded in `runs.jsonl` (a torn last line is ignored).
// Hidden from the docs (not library API): outside its module only tests/stress.rs uses
// it.
#[doc(hidden)]
pub fn done_seeds(path: &Path) -> std::io::Result<BTreeSet<u64>> {
    Ok(read_records(path)?.into_iter().map(|r| r.seed).collect())
}

/// The records of a `runs.jsonl` (missing file: none; unreadable lines skipped).
pub fn read_records(path: &Path) -> std::io::Result<Vec<RunRecord>> {
    Ok(read_records_noting(path)?.0)
}

/// The records of a `runs.jsonl`, and a `FILE:LINE: why` note for each line skipped
/// (invalid UTF-8 or not a record; a torn last line from an interrupted sweep is skipped
/// without a note). Each line is read on its own, so one bad line loses only itself.
// Hidden from the docs (not library API): outside its module only
// tests/world_bad_input.rs uses it.
#[doc(hidden)]
pub fn read_records_noting(path: &Path) -> std::io::Result<(Vec<RunRecord>, Vec<String>)> {
    let bytes = match crate::input::read_capped(path, crate::input::MAX_RUNS_BYTES) {
        Ok(b) => b,
        Err(e) if e.is_not_found() => return Ok((Vec::new(), Vec::new())),
        Err(e) => return Err(std::io::Error::other(format!("{}: {e}", path.display()))),
    };
    let torn_tail = !bytes.is_empty() && !bytes.ends_with(b"\n");
    let lines: Vec<&[u8]> = bytes.split(|b| *b == b'\n').collect();
    let (mut out, mut notes) = (Vec::new(), Vec::new());
    for (k, raw) in lines.iter().enumerate() {
        if raw.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let last = k + 1 == lines.len();
        let why = match std::str::from_utf8(raw) {
            Err(e) => format!("not UTF-8 ({e})"),
            Ok(text) => match serde_json::from_str::<RunRecord>(text) {
                Ok(r) => {
                    out.push(r);
                    continue;
                }
                Err(e) => format!("not a run record ({e})"),
            },
        };
        if !(last && torn_tail) {
            notes.push(format!("{}:{}: skipped: {why}", path.display(), k + 1));
        }
    }
    Ok((out, notes))
}
