//! Stress runs: many seeded scenarios from one base world, in parallel, each result
//! appended to `runs.jsonl` as soon as it finishes, then summarized.

mod comparison;
mod comparison_plot;
mod emit;
mod generate;
mod outcomes;
mod shard;
mod summary;
mod variants;

pub use comparison::{
    Comparison, Paired, Row, SPEED_BANDS, VariantFigures, band_of, compare, mcnemar_exact,
};
pub use generate::{Scenario, ScenarioParams, scenario};
pub use outcomes::{Outcomes, Share};
pub use shard::{SHARD_COUNT_VAR, shard_from_env};
pub use summary::{Bin, Percentiles, StressSummary, summarize, wilson};
pub use variants::{MAX_VARIANTS, Variant, variants};

use crate::run::{Contact, ControlTime, Outcome, Summary, run};
use crate::world::World;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::fs::OpenOptions;
use std::io::{Read, Seek, SeekFrom, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

/// The code a sweep's records come from: the crate version and the commit it was built
/// from (`unknown` outside a git checkout).
pub const CODE_VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "+", env!("CLEARANCE_COMMIT"));

fn yes() -> bool {
    true
}

/// One finished (or failed) run, as one line of `runs.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The scenario's seed.
    pub seed: u64,
    /// False when generating or running the scenario errored or panicked.
    pub ok: bool,
    /// The error or panic message of a failed run.
    pub error: Option<String>,
    /// What was drawn (None if generation failed).
    pub params: Option<ScenarioParams>,
    /// No arm–obstacle contact (false for a diverged run).
    pub collision_free: bool,
    /// No contact between two links of the arm (counted apart from obstacle contacts).
    #[serde(default = "yes")]
    pub self_collision_free: bool,
    /// The engine's state stopped being finite: the run stopped there.
    #[serde(default)]
    pub diverged: bool,
    /// The run's class (`Summary::outcome`); absent for a failed run and in records
    /// written before classes existed (then derived by [`RunRecord::outcome`]).
    #[serde(default)]
    pub outcome: Option<Outcome>,
    /// The task kept within its tolerance (`Summary::task`).
    #[serde(default = "yes")]
    pub task_kept: bool,
    /// Simulated time off the task, beyond its tolerance [s].
    #[serde(default)]
    pub time_off_task: f64,
    /// Largest deviation from the task [m] while off it (0 when it was kept).
    #[serde(default)]
    pub worst_task_deviation: f64,
    /// The first contact.
    pub first_contact: Option<Contact>,
    /// Smallest clearance [m] (None for a failed run).
    pub min_clearance: Option<f64>,
    /// Largest tracking error [m] (None for a failed run).
    pub max_tracking_error: Option<f64>,
    /// Steps whose QP was infeasible.
    pub infeasible_steps: usize,
    /// Steps whose solver did not converge.
    pub not_converged_steps: usize,
    /// Answers the independent check rejected ([`Summary::rejected_answers`]).
    #[serde(default)]
    pub rejected_answers: usize,
    /// Steps at which the set of active avoidance rows (obstacle and self) changed.
    #[serde(default)]
    pub row_switches: usize,
    /// Largest |Δθ̇_cmd|/dt over joints and steps [rad/s²].
    #[serde(default)]
    pub max_joint_acceleration: f64,
    /// Steps at which some motor could not follow its command.
    #[serde(default)]
    pub saturated_steps: usize,
    /// RMS of commanded − measured joint rates [rad/s].
    #[serde(default)]
    pub rate_error_rms: f64,
    /// Time in each safe action [s].
    #[serde(default)]
    pub safe_action_time: std::collections::BTreeMap<String, f64>,
    /// Longest stretch off the task (a safe action other than none) [s].
    #[serde(default)]
    pub longest_off_task: f64,
    /// |rd − re| after the last step [m] (None for a failed run).
    #[serde(default)]
    pub final_tracking_error: Option<f64>,
    /// Largest tool orientation error [rad] (None for a free orientation or a failed run).
    #[serde(default)]
    pub max_orientation_error: Option<f64>,
    /// Per-step control compute time, median and 99th percentile over the run [µs].
    #[serde(default)]
    pub control_time_us: ControlTime,
    /// Per-step measurement time (the distance queries), median and 99th percentile [µs].
    #[serde(default)]
    pub measure_time_us: ControlTime,
    /// Wall time of the run [s].
    pub wall_time: f64,
}

impl RunRecord {
    /// The record of a run that finished (completed or diverged) with summary `s`.
    pub fn finished(seed: u64, params: ScenarioParams, s: &Summary, wall: f64) -> Self {
        RunRecord {
            seed,
            ok: true,
            error: None,
            params: Some(params),
            collision_free: s.collision_free,
            self_collision_free: s.self_collision_free,
            diverged: s.divergence.is_some(),
            outcome: Some(s.outcome),
            task_kept: s.task.kept,
            time_off_task: s.task.time_off,
            worst_task_deviation: if s.task.kept {
                0.0
            } else {
                s.task.worst_position_error
            },
            first_contact: s.first_contact.clone(),
            min_clearance: Some(s.min_clearance.overall),
            max_tracking_error: Some(s.max_tracking_error),
            infeasible_steps: s.infeasible_steps,
            not_converged_steps: s.not_converged_steps,
            rejected_answers: s.rejected_answers,
            row_switches: s.hard_moments.row_switches,
            max_joint_acceleration: s
                .hard_moments
                .max_joint_acceleration
                .iter()
                .copied()
                .fold(0.0, f64::max),
            saturated_steps: s.hard_moments.saturated_steps,
            rate_error_rms: s.hard_moments.rate_error_rms,
            safe_action_time: s.hard_moments.safe_action_time.clone(),
            longest_off_task: s.hard_moments.longest_off_task,
            final_tracking_error: Some(s.final_tracking_error),
            max_orientation_error: s.max_orientation_error,
            control_time_us: s.control_time_us,
            measure_time_us: s.measure_time_us,
            wall_time: wall,
        }
    }

    fn failed(seed: u64, error: String, params: Option<ScenarioParams>, wall: f64) -> Self {
        RunRecord {
            seed,
            ok: false,
            error: Some(error),
            params,
            collision_free: false,
            self_collision_free: false,
            diverged: false,
            outcome: None,
            task_kept: false,
            time_off_task: 0.0,
            worst_task_deviation: 0.0,
            first_contact: None,
            min_clearance: None,
            max_tracking_error: None,
            infeasible_steps: 0,
            not_converged_steps: 0,
            rejected_answers: 0,
            row_switches: 0,
            max_joint_acceleration: 0.0,
            saturated_steps: 0,
            rate_error_rms: 0.0,
            safe_action_time: Default::default(),
            longest_off_task: 0.0,
            final_tracking_error: None,
            max_orientation_error: None,
            control_time_us: ControlTime::default(),
            measure_time_us: ControlTime::default(),
            wall_time: wall,
        }
    }
}

impl RunRecord {
    /// The run's class: as recorded, or (a record written before classes existed)
    /// derived from its contact flags, counting it engaged.
    pub fn outcome(&self) -> Outcome {
        self.outcome.unwrap_or_else(|| {
            Outcome::of(
                self.diverged,
                self.collision_free,
                self.self_collision_free,
                true,
                self.task_kept,
            )
        })
    }

    /// A contact of any kind: with an obstacle, of the arm with itself, or a diverged run.
    pub fn contact(&self) -> bool {
        !self.collision_free || !self.self_collision_free || self.diverged
    }
}

/// Generates and runs the scenario of `seed` (no trace).
pub fn run_seed(base: &World, seed: u64) -> RunRecord {
    let start = Instant::now();
    let Some(spec) = &base.stress else {
        return RunRecord::failed(seed, "the world has no [stress] table".into(), None, 0.0);
    };
    match scenario(base, spec, seed) {
        Err(e) => RunRecord::failed(seed, e.to_string(), None, start.elapsed().as_secs_f64()),
        Ok(sc) => match run(&sc.world, None) {
            Err(e) => RunRecord::failed(
                seed,
                e.to_string(),
                Some(sc.params),
                start.elapsed().as_secs_f64(),
            ),
            Ok(s) => RunRecord::finished(seed, sc.params, &s, start.elapsed().as_secs_f64()),
        },
    }
}

/// Which seeds a sweep covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SeedPlan {
    /// First seed.
    pub first: u64,
    /// Number of seeds before sharding.
    pub runs: u64,
    /// Only seeds ≡ `shard.0` mod `shard.1`.
    pub shard: (u64, u64),
}

/// Most runs one sweep may plan (before sharding): a bound on its time and on the size
/// of runs.jsonl.
pub const MAX_RUNS: u64 = 10_000_000;

/// Most shards a sweep may be split into (`--shard K/M`, a scheduler's count): a
/// Kubernetes Indexed Job's own limit on completions; `stress-report` keeps one counter
/// per shard.
pub const MAX_SHARDS: u64 = 100_000;

/// Most parallel runs (`--jobs`): each is a thread holding its own world.
pub const MAX_JOBS: usize = 1024;

impl SeedPlan {
    /// A plan of `runs` seeds from `first`, sharded as `shard` (index, count); refused
    /// beyond [`MAX_RUNS`] or past the largest seed.
    pub fn new(first: u64, runs: u64, shard: (u64, u64)) -> Result<Self, String> {
        if runs == 0 || runs > MAX_RUNS {
            return Err(format!("--runs {runs}: expected 1 to {MAX_RUNS}"));
        }
        if shard.1 > MAX_SHARDS {
            return Err(format!(
                "shard {}/{}: expected a shard count of at most {MAX_SHARDS}",
                shard.0, shard.1
            ));
        }
        if first.checked_add(runs).is_none() {
            return Err(format!(
                "stress.seed {first} + --runs {runs} passes the largest seed"
            ));
        }
        Ok(SeedPlan { first, runs, shard })
    }

    /// The seeds of this shard, in order.
    pub fn seeds(&self) -> Vec<u64> {
        (self.first..self.first + self.runs)
            .filter(|s| s % self.shard.1 == self.shard.0)
            .collect()
    }
}

/// Seeds already recorded in `runs.jsonl` (a torn last line is ignored).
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
                RunRecord::failed(
                    seed,
                    format!("panicked: {msg}"),
                    None,
                    start.elapsed().as_secs_f64(),
                )
            });
            let line = serde_json::to_string(&record).map_err(std::io::Error::other)?;
            let mut guard = sink.lock().unwrap_or_else(|e| e.into_inner());
            let (file, records, collisions) = &mut *guard;
            writeln!(file, "{line}")?;
            file.flush()?;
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
