//! `stress-report`'s side of a sweep: checking that folders are shards of one sweep
//! (naming the first sweep.json field that differs, the shards missing or given twice),
//! and reading their records — each one a seed of its folder's plan.

use super::{MAX_SHARDS, RunRecord, SWEEP_FIELDS, SweepError, SweepIdentity, read_records_noting};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Folders found to be shards of one sweep.
#[derive(Debug)]
// Hidden from the docs: `same_sweep`'s answer, which only the binary
// (src/cli/stress_cmd.rs) reads; not library API.
#[doc(hidden)]
pub struct SameSweep {
    /// The first folder's sweep.json (`None`: one folder without one, e.g. written from
    /// the library, summarized as it stands).
    pub identity: Option<SweepIdentity>,
    /// Warnings: a folder without sweep.json, shards missing.
    pub notes: Vec<String>,
}

/// Refuses to merge folders of different sweeps, naming the first field that differs
/// (the world too unless `combine_worlds`), and shards given twice or of different
/// counts; notes shards missing.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub fn same_sweep(dirs: &[PathBuf], combine_worlds: bool) -> Result<SameSweep, SweepError> {
    let mut notes = Vec::new();
    if let [only] = dirs
        && !only.join("sweep.json").exists()
    {
        notes.push(format!(
            "{}: no sweep.json; summarizing its records as one sweep",
            only.display()
        ));
        return Ok(SameSweep {
            identity: None,
            notes,
        });
    }
    let Some(first_dir) = dirs.first() else {
        return Err(SweepError::NoFolders);
    };
    let first = SweepIdentity::read(first_dir)?;
    let fields: Vec<&'static str> = SWEEP_FIELDS
        .into_iter()
        .filter(|f| !combine_worlds || !f.starts_with("world"))
        .collect();
    let mut shards: Vec<(PathBuf, super::Shard)> = Vec::new();
    for d in dirs {
        let other = SweepIdentity::read(d)?;
        if let Some(diff) = first.differing(&other, &fields) {
            return Err(SweepError::DifferentSweeps {
                first: first_dir.clone(),
                other: d.clone(),
                field: diff.field,
                a: diff.first,
                b: diff.second,
            });
        }
        shards.push((other.world.clone(), other.shard));
    }
    // Shards of one world's sweep: say which of its M are missing or given twice.
    shards.sort_by(|a, b| a.0.cmp(&b.0));
    for group in shards.chunk_by(|a, b| a.0 == b.0) {
        let m = group[0].1.count;
        if m > MAX_SHARDS {
            return Err(SweepError::ShardCount { count: m });
        }
        let mut seen = vec![0usize; m as usize];
        for (_, s) in group {
            if s.count != m || s.index >= m {
                return Err(SweepError::ShardCounts {
                    index: s.index,
                    count: s.count,
                    other: m,
                });
            }
            seen[s.index as usize] += 1;
        }
        if let Some(k) = seen.iter().position(|&c| c > 1) {
            return Err(SweepError::ShardTwice {
                index: k as u64,
                count: m,
            });
        }
        let missing: Vec<String> = seen
            .iter()
            .enumerate()
            .filter(|(_, c)| **c == 0)
            .map(|(k, _)| format!("{k}/{m}"))
            .collect();
        if !missing.is_empty() {
            notes.push(format!(
                "merging {} of {m} shards; missing {}",
                m as usize - missing.len(),
                missing.join(", ")
            ));
        }
    }
    Ok(SameSweep {
        identity: Some(first),
        notes,
    })
}

/// The records of `dirs`, and notes on lines skipped. A record whose seed is not one of
/// its folder's plan (sweep.json's first seed, `--runs` and shard) is refused: it is
/// another sweep's, and counting it would change the rates. With `distinct_seeds`, a
/// seed found in two folders (two worlds drawing it differently) is refused.
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub fn read_all(
    dirs: &[PathBuf],
    distinct_seeds: bool,
) -> Result<(Vec<RunRecord>, Vec<String>), SweepError> {
    let mut records = Vec::new();
    let mut all_notes = Vec::new();
    let mut owner: BTreeMap<u64, &Path> = BTreeMap::new();
    for d in dirs {
        let path = d.join("runs.jsonl");
        if !path.exists() {
            return Err(SweepError::NoRuns { dir: d.clone() });
        }
        let (found, notes) = read_records_noting(&path).map_err(|source| SweepError::Io {
            path: path.clone(),
            source,
        })?;
        all_notes.extend(notes);
        let plan = match d.join("sweep.json").exists() {
            true => SweepIdentity::read(d)?.plan(),
            false => None,
        };
        if let Some(plan) = plan
            && let Some(r) = found.iter().find(|r| !plan.holds(r.seed))
        {
            return Err(SweepError::ForeignSeed {
                seed: r.seed,
                runs: path,
                plan: plan.to_string(),
            });
        }
        if distinct_seeds {
            for r in &found {
                if let Some(other) = owner.insert(r.seed, d).filter(|o| *o != d.as_path()) {
                    return Err(SweepError::SeedInBoth {
                        seed: r.seed,
                        first: other.to_path_buf(),
                        second: d.clone(),
                    });
                }
            }
        }
        records.extend(found);
    }
    Ok((records, all_notes))
}

/// Refuses an output folder that is one of the inputs (its summary.json would be
/// overwritten by the merge).
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/stress_cmd.rs) uses it.
#[doc(hidden)]
pub fn check_out(out: &Path, dirs: &[PathBuf]) -> Result<(), SweepError> {
    let canon = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let o = canon(out);
    match dirs.iter().find(|d| canon(d) == o) {
        Some(d) => Err(SweepError::OutIsInput { out: d.clone() }),
        None => Ok(()),
    }
}
