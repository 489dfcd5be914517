//! The capability envelope of a sweep: collision rate with a confidence interval,
//! infeasibility, clearance and tracking percentiles, by speed and count bins.

use super::RunRecord;
use crate::run::quantile;
use serde::Serialize;

/// Percentiles of one figure over runs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Percentiles {
    /// Smallest.
    pub min: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

/// Percentiles of `v` (by [`quantile`]); `None` when empty.
pub(super) fn percentiles(mut v: Vec<f64>) -> Option<Percentiles> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| quantile(&v, q).expect("not empty");
    Some(Percentiles {
        min: v[0],
        p5: at(0.05),
        p50: at(0.5),
        p95: at(0.95),
        max: v[v.len() - 1],
    })
}

/// Wilson score interval (95 %) for k successes in n trials.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n, z) = (k as f64, n as f64, 1.959_964);
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / (1.0 + z * z / n);
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Figures for a set of runs (all, or one bin).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Bin {
    /// What the bin holds, e.g. "speed 0.10–0.20 m/s".
    pub label: String,
    /// Runs that finished.
    pub runs: usize,
    /// Runs with a contact.
    pub collisions: usize,
    /// collisions / runs.
    pub collision_rate: f64,
    /// 95 % Wilson interval of the collision rate.
    pub collision_ci95: (f64, f64),
    /// Share of runs with at least one infeasible step.
    pub infeasible_rate: f64,
    /// Answers the independent check rejected, summed over the runs
    /// ([`RunRecord::rejected_answers`]).
    pub rejected_answers: usize,
    /// Min clearance per run [m].
    pub min_clearance: Option<Percentiles>,
    /// Max tracking error per run [m].
    pub max_tracking_error: Option<Percentiles>,
}

fn bin(label: String, runs: &[&RunRecord]) -> Bin {
    let n = runs.len();
    let collisions = runs.iter().filter(|r| !r.collision_free).count();
    let infeasible = runs.iter().filter(|r| r.infeasible_steps > 0).count();
    Bin {
        label,
        runs: n,
        collisions,
        collision_rate: if n > 0 {
            collisions as f64 / n as f64
        } else {
            0.0
        },
        collision_ci95: wilson(collisions, n),
        infeasible_rate: if n > 0 {
            infeasible as f64 / n as f64
        } else {
            0.0
        },
        rejected_answers: runs.iter().map(|r| r.rejected_answers).sum(),
        min_clearance: percentiles(runs.iter().filter_map(|r| r.min_clearance).collect()),
        max_tracking_error: percentiles(runs.iter().filter_map(|r| r.max_tracking_error).collect()),
    }
}

/// A sweep's summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StressSummary {
    /// Records read (finished and failed).
    pub records: usize,
    /// Runs that errored or panicked, with their seeds.
    pub failed: Vec<(u64, String)>,
    /// Seeds of runs whose engine state stopped being finite (counted as collisions).
    pub diverged: Vec<u64>,
    /// All finished runs.
    pub overall: Bin,
    /// By the fastest obstacle's speed (four equal-width bins over the observed range).
    pub by_speed: Vec<Bin>,
    /// By obstacle count.
    pub by_count: Vec<Bin>,
}

/// Summarizes records (one per seed; a later duplicate replaces an earlier one).
pub fn summarize(records: &[RunRecord]) -> StressSummary {
    let mut by_seed = std::collections::BTreeMap::new();
    for r in records {
        by_seed.insert(r.seed, r);
    }
    let all: Vec<&RunRecord> = by_seed.values().copied().collect();
    let ok: Vec<&RunRecord> = all.iter().copied().filter(|r| r.ok).collect();
    let failed = all
        .iter()
        .filter(|r| !r.ok)
        .map(|r| (r.seed, r.error.clone().unwrap_or_default()))
        .collect();
    let speed = |r: &RunRecord| r.params.as_ref().map_or(0.0, |p| p.max_speed);
    let count = |r: &RunRecord| r.params.as_ref().map_or(0, |p| p.obstacles);
    let (lo, hi) = ok
        .iter()
        .map(|r| speed(r))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let mut by_speed = Vec::new();
    if lo.is_finite() {
        let w = ((hi - lo) / 4.0).max(1e-12);
        for b in 0..4 {
            let (a, z) = (lo + w * b as f64, lo + w * (b + 1) as f64);
            let members: Vec<&RunRecord> = ok
                .iter()
                .copied()
                .filter(|r| {
                    let s = speed(r);
                    s >= a && (s < z || (b == 3 && s <= hi))
                })
                .collect();
            by_speed.push(bin(format!("speed {a:.3}–{z:.3} m/s"), &members));
        }
    }
    let counts: std::collections::BTreeSet<usize> = ok.iter().map(|r| count(r)).collect();
    let by_count = counts
        .into_iter()
        .map(|c| {
            let members: Vec<&RunRecord> = ok.iter().copied().filter(|r| count(r) == c).collect();
            bin(format!("{c} obstacles"), &members)
        })
        .collect();
    StressSummary {
        records: all.len(),
        failed,
        diverged: ok.iter().filter(|r| r.diverged).map(|r| r.seed).collect(),
        overall: bin("all".into(), &ok),
        by_speed,
        by_count,
    }
}

impl std::fmt::Display for StressSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{} runs, {} failed, {} diverged",
            self.records,
            self.failed.len(),
            self.diverged.len()
        )?;
        writeln!(
            f,
            "{:<26} {:>6} {:>6} {:>18} {:>11} {:>13} {:>13}",
            "bin", "runs", "coll.", "rate (95% CI)", "infeasible", "clear. p5 mm", "track p95 mm"
        )?;
        for b in std::iter::once(&self.overall)
            .chain(&self.by_speed)
            .chain(&self.by_count)
        {
            let mm = |p: &Option<Percentiles>, pick: fn(&Percentiles) -> f64| {
                p.as_ref()
                    .map_or("-".to_string(), |p| format!("{:.2}", 1e3 * pick(p)))
            };
            writeln!(
                f,
                "{:<26} {:>6} {:>6} {:>6.3} ({:.3}–{:.3}) {:>10.1}% {:>13} {:>13}",
                b.label,
                b.runs,
                b.collisions,
                b.collision_rate,
                b.collision_ci95.0,
                b.collision_ci95.1,
                100.0 * b.infeasible_rate,
                mm(&b.min_clearance, |p| p.p5),
                mm(&b.max_tracking_error, |p| p.p95),
            )?;
        }
        for (seed, e) in &self.failed {
            writeln!(f, "failed seed {seed}: {e}")?;
        }
        for seed in &self.diverged {
            writeln!(f, "diverged seed {seed} (counted as a collision)")?;
        }
        Ok(())
    }
}
