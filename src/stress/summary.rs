//! The capability envelope of a sweep: collision rate with a confidence interval,
//! infeasibility, clearance and tracking percentiles, by speed and count bins.

use super::{Outcomes, RunRecord, SPEED_BANDS, band_of};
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
// Hidden from the docs (not library API): outside its module only tests/stress.rs uses
// it.
#[doc(hidden)]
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
    /// What the bin holds: "all", a speed band's label as in [`SPEED_BANDS`] and
    /// comparison.md (e.g. "0.2–0.5 m/s"), or an obstacle count ("1 obstacle", "3 obstacles").
    pub label: String,
    /// Runs that finished.
    pub runs: usize,
    /// Runs with a contact of any kind: an obstacle, the arm with itself, or a diverged
    /// run ([`RunRecord::contact`]).
    pub collisions: usize,
    /// Of those, runs in which the arm touched itself.
    pub self_collisions: usize,
    /// collisions / runs.
    pub collision_rate: f64,
    /// 95 % Wilson interval of the collision rate.
    pub collision_ci95: (f64, f64),
    /// Share of runs with at least one infeasible step.
    pub infeasible_rate: f64,
    /// Answers the independent check rejected, summed over the runs
    /// ([`RunRecord::rejected_answers`]).
    pub rejected_answers: usize,
    /// Min clearance per run \[m\].
    pub min_clearance: Option<Percentiles>,
    /// Max tracking error per run \[m\].
    pub max_tracking_error: Option<Percentiles>,
    /// The runs' outcome classes, and the contact rate over the engaged runs.
    pub outcomes: Outcomes,
}

fn bin(label: String, runs: &[&RunRecord]) -> Bin {
    let n = runs.len();
    let collisions = runs.iter().filter(|r| r.contact()).count();
    let infeasible = runs.iter().filter(|r| r.infeasible_steps > 0).count();
    Bin {
        label,
        runs: n,
        collisions,
        self_collisions: runs.iter().filter(|r| !r.self_collision_free).count(),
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
        outcomes: Outcomes::of(runs),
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
    /// By the fastest obstacle's speed, in the bands every report uses ([`SPEED_BANDS`];
    /// bands without runs left out).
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
    let by_speed = SPEED_BANDS
        .iter()
        .enumerate()
        .filter_map(|(b, (label, _, _))| {
            let members: Vec<&RunRecord> = ok
                .iter()
                .copied()
                .filter(|r| band_of(speed(r)) == b)
                .collect();
            // the label comparison.md's columns carry, so both read the same
            (!members.is_empty()).then(|| bin(label.to_string(), &members))
        })
        .collect();
    let counts: std::collections::BTreeSet<usize> = ok.iter().map(|r| count(r)).collect();
    let by_count = counts
        .into_iter()
        .map(|c| {
            let members: Vec<&RunRecord> = ok.iter().copied().filter(|r| count(r) == c).collect();
            let word = if c == 1 { "obstacle" } else { "obstacles" };
            bin(format!("{c} {word}"), &members)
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
        let runs = |n: usize| format!("{n} run{}", if n == 1 { "" } else { "s" });
        writeln!(
            f,
            "{}, {} failed, {} diverged",
            runs(self.records),
            self.failed.len(),
            self.diverged.len()
        )?;
        writeln!(
            f,
            "{:<22} {:>5} {:>7} {:>8} {:>20} {:>20} {:>10} {:>13} {:>13}",
            "bin",
            "runs",
            "engaged",
            "contacts",
            "rate, all (95% CI)",
            "rate, engaged",
            "infeasible",
            "clear. p5",
            "track p95"
        )?;
        let groups: [(&str, &[Bin]); 3] = [
            ("", std::slice::from_ref(&self.overall)),
            ("by the fastest obstacle's speed:", &self.by_speed),
            ("by obstacle count:", &self.by_count),
        ];
        for (head, bins) in groups {
            if !head.is_empty() && !bins.is_empty() {
                writeln!(f, "{head}")?;
            }
            for b in bins {
                let mm = |p: &Option<Percentiles>, pick: fn(&Percentiles) -> f64| {
                    p.as_ref()
                        .map_or("-".to_string(), |p| format!("{:.2} mm", 1e3 * pick(p)))
                };
                let e = &b.outcomes.engaged_contact;
                let engaged = match b.outcomes.engaged {
                    0 => "- (none engaged)".to_string(),
                    _ => format!("{:.3} ({:.3}–{:.3})", e.rate, e.ci95.0, e.ci95.1),
                };
                let label = if head.is_empty() {
                    b.label.clone()
                } else {
                    format!("  {}", b.label)
                };
                writeln!(
                    f,
                    "{:<22} {:>5} {:>7} {:>8} {:>6.3} ({:.3}–{:.3}) {:>20} {:>9.1}% {:>13} {:>13}",
                    label,
                    b.runs,
                    b.outcomes.engaged,
                    b.collisions,
                    b.collision_rate,
                    b.collision_ci95.0,
                    b.collision_ci95.1,
                    engaged,
                    100.0 * b.infeasible_rate,
                    mm(&b.min_clearance, |p| p.p5),
                    mm(&b.max_tracking_error, |p| p.p95),
                )?;
            }
        }
        let classes: Vec<String> = crate::run::Outcome::ALL
            .iter()
            .map(|o| format!("{o} {}", self.overall.outcomes.count(*o)))
            .collect();
        writeln!(
            f,
            "outcomes: {} (runs with a self-contact: {}, counted as contacts)",
            classes.join(", "),
            self.overall.self_collisions
        )?;
        for (seed, e) in &self.failed {
            writeln!(f, "failed seed {seed}: {e}")?;
        }
        for seed in &self.diverged {
            writeln!(f, "diverged seed {seed} (counted as a collision)")?;
        }
        Ok(())
    }
}
