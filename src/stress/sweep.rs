//! Running seeds in parallel, each record appended to `runs.jsonl` the moment its run
//! finishes — with one write of a whole line to a file opened for appending, so no two
//! records can interleave — and a variant's resumable sweep into its folder.

use super::{
    RunRecord, SeedPlan, StressSummary, SweepError, done_seeds, read_records_noting, summarize,
};
use crate::world::World;
use rayon::prelude::*;
use std::fs::OpenOptions;
use std::io::{Read, Seek, SeekFrom, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Progress callback: (done, total, collisions so far).
pub type Progress<'a> = &'a (dyn Fn(usize, usize, usize) + Sync);

/// Runs `seeds` on `jobs` threads with `run_one`, appending each record to `out`
/// (`runs.jsonl`) the moment it finishes. A panic in `run_one` becomes a failed
/// record; the other seeds go on. Returns the new records.
pub fn sweep(
    seeds: &[u64],
    jobs: usize,
    out: &Path,
    run_one: &(dyn Fn(u64) -> RunRecord + Sync),
    progress: Progress,
) -> std::io::Result<Vec<RunRecord>> {
    try_sweep(seeds, jobs, out, &|seed| Ok(run_one(seed)), progress)
}

/// As [`sweep`], with a `run_one` that can stop the sweep: its first error (a user's
/// controller that failed, say) is returned once the seeds in flight are done, no
/// record of that seed is written, and the records already written stay whole lines
/// (a resumed sweep runs the rest).
pub fn try_sweep(
    seeds: &[u64],
    jobs: usize,
    out: &Path,
    run_one: &(dyn Fn(u64) -> std::io::Result<RunRecord> + Sync),
    progress: Progress,
) -> std::io::Result<Vec<RunRecord>> {
    let mut file = OpenOptions::new()
        .create(true)
        .append(true)
        .read(true)
        .open(out)?;
    // An interrupted sweep may have left a torn line: start on a fresh one.
    let len = file.metadata()?.len();
    if len > 0 {
        let mut last = [0u8; 1];
        file.seek(SeekFrom::Start(len - 1))?;
        file.read_exact(&mut last)?;
        if last[0] != b'\n' {
            file.write_all(b"\n")?;
        }
    }
    let sink = Mutex::new((file, Vec::new(), 0usize));
    let total = seeds.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(std::io::Error::other)?;
    let result: std::io::Result<()> = pool.install(|| {
        seeds.par_iter().try_for_each(|&seed| {
            let start = Instant::now();
            let record = catch_unwind(AssertUnwindSafe(|| run_one(seed))).unwrap_or_else(|p| {
                let msg = p
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "panic".into());
                Ok(RunRecord::failed(
                    seed,
                    format!("panicked: {msg}"),
                    None,
                    start.elapsed().as_secs_f64(),
                ))
            })?;
            let mut line = serde_json::to_string(&record).map_err(std::io::Error::other)?;
            line.push('\n');
            let mut guard = sink.lock().unwrap_or_else(|e| e.into_inner());
            let (file, records, collisions) = &mut *guard;
            // One write of the whole line to a file opened for appending: another
            // writer's line (there should be none: the folder is locked) cannot land
            // inside it.
            file.write_all(line.as_bytes())?;
            if record.ok && !record.collision_free {
                *collisions += 1;
            }
            records.push(record);
            progress(records.len(), total, *collisions);
            Ok(())
        })
    });
    result?;
    let (_, records, _) = sink.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(records)
}

/// A variant's seeds still to run in `dir` (those of `plan` not yet in its runs.jsonl),
/// and how many are already done.
pub fn pending(plan: &SeedPlan, dir: &Path) -> Result<(Vec<u64>, usize), SweepError> {
    let runs = dir.join("runs.jsonl");
    let done = done_seeds(&runs).map_err(|source| SweepError::Io {
        path: runs.clone(),
        source,
    })?;
    let seeds: Vec<u64> = plan
        .seeds()
        .into_iter()
        .filter(|s| !done.contains(s))
        .collect();
    let already = plan.seeds().len() - seeds.len();
    Ok((seeds, already))
}

/// What [`run_variant`] did.
#[derive(Debug)]
pub struct VariantRun {
    /// All the folder's records (earlier ones of a resumed sweep too).
    pub records: Vec<RunRecord>,
    /// Their summary, written to `DIR/summary.json`.
    pub summary: StressSummary,
    /// Seeds run now.
    pub ran: usize,
    /// Wall time of the runs \[s\].
    pub wall: f64,
    /// `FILE:LINE: skipped …` notes of unreadable runs.jsonl lines.
    pub notes: Vec<String>,
    /// Where the summary went.
    pub summary_path: PathBuf,
}

/// Runs `seeds` of `base` into `dir/runs.jsonl` (appending), then summarizes every
/// record of the folder into `dir/summary.json`. The caller holds the folder (see
/// [`super::claim`]).
pub fn run_variant(
    base: &World,
    seeds: &[u64],
    dir: &Path,
    jobs: usize,
    progress: Progress,
) -> Result<VariantRun, SweepError> {
    run_variant_with(
        seeds,
        dir,
        jobs,
        &|seed| Ok(super::run_seed(base, seed)),
        progress,
    )
}

/// As [`run_variant`], each seed run by `run_one` (the scenario of a seed with a user's
/// controller in the loop, say: [`super::run_seed_with`]); its first error stops the
/// sweep ([`try_sweep`]).
pub fn run_variant_with(
    seeds: &[u64],
    dir: &Path,
    jobs: usize,
    run_one: &(dyn Fn(u64) -> std::io::Result<RunRecord> + Sync),
    progress: Progress,
) -> Result<VariantRun, SweepError> {
    let runs = dir.join("runs.jsonl");
    let io = |source| SweepError::Io {
        path: runs.clone(),
        source,
    };
    let started = Instant::now();
    try_sweep(seeds, jobs, &runs, run_one, progress).map_err(io)?;
    let wall = started.elapsed().as_secs_f64();
    let (records, notes) = read_records_noting(&runs).map_err(io)?;
    let summary = summarize(&records);
    let summary_path = dir.join("summary.json");
    super::write_json(&summary_path, &summary)?;
    Ok(VariantRun {
        records,
        summary,
        ran: seeds.len(),
        wall,
        notes,
        summary_path,
    })
}
