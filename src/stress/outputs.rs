//! A sweep's summary and a `--vary` sweep's comparison, written into its folder.

use super::{Comparison, RunRecord, StressSummary, SweepError, compare, summarize};
use std::path::Path;

/// Writes `value` as pretty JSON to `path` (whole or not at all).
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), SweepError> {
    let json = serde_json::to_string_pretty(value).map_err(|e| SweepError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    crate::run::write_atomic(path, json + "\n").map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Summarizes `records` into `dir/summary.json`.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub fn write_summary(dir: &Path, records: &[RunRecord]) -> Result<StressSummary, SweepError> {
    let summary = summarize(records);
    write_json(&dir.join("summary.json"), &summary)?;
    Ok(summary)
}

/// Compares the variants (name, overrides, records) into `out/comparison.json` and
/// `out/comparison.md`; returns the comparison (its figure is the caller's to draw:
/// [`Comparison::chart`]).
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub fn write_comparison(
    out: &Path,
    variants: &[(String, Vec<String>, Vec<RunRecord>)],
) -> Result<Comparison, SweepError> {
    let c = compare(variants);
    write_json(&out.join("comparison.json"), &c)?;
    let path = out.join("comparison.md");
    crate::run::write_atomic(&path, c.markdown())
        .map_err(|source| SweepError::Io { path, source })?;
    Ok(c)
}
