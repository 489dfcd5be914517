//! Variants of one sweep side by side on the same seeds: collision rate with its Wilson
//! interval per variant and obstacle-speed band, paired differences against the first
//! variant with an exact McNemar test, and the hard-moment and compute-time figures.

use super::summary::{Percentiles, percentiles, wilson};
use super::{Outcomes, RunRecord};
use crate::run::{Outcome, quantile};
use serde::Serialize;
use std::collections::BTreeMap;

/// The obstacle-speed bands of every comparison [m/s]: (label, lower, upper], the first
/// from 0 inclusive.
pub const SPEED_BANDS: [(&str, f64, f64); 4] = [
    ("≤ 0.2 m/s", 0.0, 0.2),
    ("0.2–0.5 m/s", 0.2, 0.5),
    ("0.5–1.0 m/s", 0.5, 1.0),
    ("> 1.0 m/s", 1.0, f64::INFINITY),
];

/// The band index of a run's fastest obstacle speed.
// Hidden from the docs (not library API): outside its module only tests/stress.rs,
// tests/variants.rs use it.
#[doc(hidden)]
pub fn band_of(speed: f64) -> usize {
    SPEED_BANDS
        .iter()
        .position(|&(_, lo, hi)| speed <= hi && (speed > lo || lo == 0.0))
        .unwrap_or(SPEED_BANDS.len() - 1)
}

/// One variant's figures over a set of runs (all, or one speed band).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct BandFigures {
    /// "all" or the band's label.
    pub label: String,
    /// Runs that finished.
    pub runs: usize,
    /// Mean of the runs' fastest obstacle speed [m/s].
    pub mean_max_speed: f64,
    /// Runs with a contact of any kind: an obstacle, the arm with itself, or a diverged
    /// run ([`RunRecord::contact`]).
    pub collisions: usize,
    /// Of those, runs in which the arm touched itself.
    pub self_collisions: usize,
    /// collisions / runs.
    pub collision_rate: f64,
    /// 95 % Wilson interval of the collision rate.
    pub collision_ci95: (f64, f64),
    /// Min clearance per run \[m\].
    pub min_clearance: Option<Percentiles>,
    /// Max tracking error per run \[m\].
    pub max_tracking_error: Option<Percentiles>,
    /// Mean row switches per run.
    pub mean_row_switches: f64,
    /// Mean saturated steps per run.
    pub mean_saturated_steps: f64,
    /// Answers the independent check rejected, summed over the runs.
    pub rejected_answers: usize,
    /// Share of simulated time in each safe action (none, track, avoid, hold).
    pub safe_action_share: BTreeMap<String, f64>,
    /// Median over runs of each run's median control-step time \[µs\].
    pub control_time_p50_us: f64,
    /// Median over runs of each run's 99th-percentile control-step time \[µs\].
    pub control_time_p99_us: f64,
    /// The runs' outcome classes, and the contact rate over the engaged runs.
    pub outcomes: Outcomes,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    quantile(&v, 0.5).unwrap_or(0.0)
}

fn row(label: &str, runs: &[&RunRecord]) -> BandFigures {
    let n = runs.len();
    let collisions = runs.iter().filter(|r| r.contact()).count();
    let mean = |f: fn(&RunRecord) -> f64| {
        if n == 0 {
            0.0
        } else {
            runs.iter().map(|r| f(r)).sum::<f64>() / n as f64
        }
    };
    let mut time: BTreeMap<String, f64> = BTreeMap::new();
    for r in runs {
        for (a, t) in &r.safe_action_time {
            *time.entry(a.clone()).or_default() += t;
        }
    }
    let total: f64 = time.values().sum();
    for t in time.values_mut() {
        *t = if total > 0.0 { *t / total } else { 0.0 };
    }
    BandFigures {
        label: label.into(),
        runs: n,
        mean_max_speed: mean(|r| r.params.as_ref().map_or(0.0, |p| p.max_speed)),
        collisions,
        self_collisions: runs.iter().filter(|r| !r.self_collision_free).count(),
        collision_rate: if n > 0 {
            collisions as f64 / n as f64
        } else {
            0.0
        },
        collision_ci95: wilson(collisions, n),
        min_clearance: percentiles(runs.iter().filter_map(|r| r.min_clearance).collect()),
        max_tracking_error: percentiles(runs.iter().filter_map(|r| r.max_tracking_error).collect()),
        mean_row_switches: mean(|r| r.row_switches as f64),
        mean_saturated_steps: mean(|r| r.saturated_steps as f64),
        rejected_answers: runs.iter().map(|r| r.rejected_answers).sum(),
        safe_action_share: time,
        control_time_p50_us: median(runs.iter().map(|r| r.control_time_us.p50).collect()),
        control_time_p99_us: median(runs.iter().map(|r| r.control_time_us.p99).collect()),
        outcomes: Outcomes::of(runs),
    }
}

/// Exact two-sided McNemar test: the probability, under "neither variant collides more
/// often", of a split of the `b + c` discordant seeds at least as uneven as (b, c).
// Hidden from the docs (not library API): outside its module only tests/variants.rs uses
// it.
#[doc(hidden)]
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let k = b.min(c);
    // Σ_{i ≤ k} C(n, i) / 2^n in logs (n may be in the thousands).
    let mut ln_term = -(n as f64) * std::f64::consts::LN_2;
    let mut tail = 0.0;
    for i in 0..=k {
        tail += ln_term.exp();
        ln_term += ((n - i) as f64).ln() - ((i + 1) as f64).ln();
    }
    (2.0 * tail).min(1.0)
}

/// One variant against the baseline (the first variant) on the seeds both finished.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Paired {
    /// The variant.
    pub variant: String,
    /// Seeds both finished.
    pub seeds: usize,
    /// Seeds where both collided.
    pub both: usize,
    /// Seeds where only the baseline collided.
    pub only_baseline: usize,
    /// Seeds where only this variant collided.
    pub only_variant: usize,
    /// Collision rate of the variant minus the baseline's, on these seeds.
    pub rate_difference: f64,
    /// Exact two-sided McNemar p-value of the discordant seeds.
    pub p_value: f64,
}

/// One variant of the comparison.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct VariantFigures {
    /// Folder name.
    pub name: String,
    /// Its `--set` overrides.
    pub sets: Vec<String>,
    /// Over all its finished runs.
    pub overall: BandFigures,
    /// Per speed band with runs.
    pub by_speed: Vec<BandFigures>,
}

/// The whole comparison (comparison.json).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Comparison {
    /// The baseline every paired difference is against.
    pub baseline: String,
    /// Per variant, in `--vary` order.
    pub variants: Vec<VariantFigures>,
    /// Each other variant against the baseline.
    pub paired: Vec<Paired>,
}

/// Compares the variants' records (name, `--set` overrides, records; one per seed, a
/// later duplicate replacing an earlier one).
pub fn compare(variants: &[(String, Vec<String>, Vec<RunRecord>)]) -> Comparison {
    let finished: Vec<BTreeMap<u64, &RunRecord>> = variants
        .iter()
        .map(|(_, _, recs)| {
            // One record per seed, the later kept (as the summaries do), then the finished.
            let by_seed: BTreeMap<u64, &RunRecord> = recs.iter().map(|r| (r.seed, r)).collect();
            by_seed.into_iter().filter(|(_, r)| r.ok).collect()
        })
        .collect();
    let speed = |r: &RunRecord| r.params.as_ref().map_or(0.0, |p| p.max_speed);
    let figures = variants
        .iter()
        .zip(&finished)
        .map(|((name, sets, _), ok)| {
            let all: Vec<&RunRecord> = ok.values().copied().collect();
            let by_speed = SPEED_BANDS
                .iter()
                .enumerate()
                .filter_map(|(b, (label, _, _))| {
                    let members: Vec<&RunRecord> = all
                        .iter()
                        .copied()
                        .filter(|r| band_of(speed(r)) == b)
                        .collect();
                    (!members.is_empty()).then(|| row(label, &members))
                })
                .collect();
            VariantFigures {
                name: name.clone(),
                sets: sets.clone(),
                overall: row("all", &all),
                by_speed,
            }
        })
        .collect();
    let mut paired = Vec::new();
    if let Some((base, rest)) = finished.split_first() {
        for ((name, _, _), other) in variants[1..].iter().zip(rest) {
            let (mut both, mut only_b, mut only_v, mut seeds) = (0, 0, 0, 0);
            for (seed, rb) in base {
                let Some(rv) = other.get(seed) else { continue };
                seeds += 1;
                match (rb.contact(), rv.contact()) {
                    (true, true) => both += 1,
                    (true, false) => only_b += 1,
                    (false, true) => only_v += 1,
                    (false, false) => {}
                }
            }
            paired.push(Paired {
                variant: name.clone(),
                seeds,
                both,
                only_baseline: only_b,
                only_variant: only_v,
                rate_difference: if seeds > 0 {
                    (only_v as f64 - only_b as f64) / seeds as f64
                } else {
                    0.0
                },
                p_value: mcnemar_exact(only_b, only_v),
            });
        }
    }
    Comparison {
        baseline: variants.first().map_or(String::new(), |v| v.0.clone()),
        variants: figures,
        paired,
    }
}

impl Comparison {
    /// comparison.md: the variants, the speed bands, and the paired differences.
    pub fn markdown(&self) -> String {
        let mm = |p: &Option<Percentiles>, pick: fn(&Percentiles) -> f64| {
            p.as_ref()
                .map_or("–".to_string(), |p| format!("{:.2}", 1e3 * pick(p)))
        };
        let share =
            |r: &BandFigures, a: &str| 100.0 * r.safe_action_share.get(a).copied().unwrap_or(0.0);
        let mut s = String::from(
            "| variant | runs | engaged | contact rate, all runs (95 % CI) | contact rate, engaged runs (95 % CI) | self-collisions | min clearance p5 / p50 [mm] | max tracking error p50 / p95 [mm] | row switches / run | saturated steps / run | time in track / avoid / relax / hold [%] | rejected answers | control step p50 / p99 [µs] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for v in &self.variants {
            let r = &v.overall;
            s += &format!(
                "| {} | {} | {} | {:.3} ({:.3}–{:.3}) | {:.3} ({:.3}–{:.3}) | {} | {} / {} | {} / {} | {:.1} | {:.1} | {:.2} / {:.2} / {:.2} / {:.2} | {} | {:.1} / {:.1} |\n",
                v.name,
                r.runs,
                r.outcomes.engaged,
                r.collision_rate,
                r.collision_ci95.0,
                r.collision_ci95.1,
                r.outcomes.engaged_contact.rate,
                r.outcomes.engaged_contact.ci95.0,
                r.outcomes.engaged_contact.ci95.1,
                r.self_collisions,
                mm(&r.min_clearance, |p| p.p5),
                mm(&r.min_clearance, |p| p.p50),
                mm(&r.max_tracking_error, |p| p.p50),
                mm(&r.max_tracking_error, |p| p.p95),
                r.mean_row_switches,
                r.mean_saturated_steps,
                share(r, "track"),
                share(r, "avoid"),
                share(r, "relax"),
                share(r, "hold"),
                r.rejected_answers,
                r.control_time_p50_us,
                r.control_time_p99_us,
            );
        }
        s += "\nOutcome classes: runs (share, 95 % CI). A run is engaged when some guarded pair came within the engaged distance; contacts include self-contacts and diverged runs.\n\n| variant |";
        for o in Outcome::ALL {
            s += &format!(" {o} |");
        }
        s += "\n|---|";
        s += &"---|".repeat(Outcome::ALL.len());
        s += "\n";
        for v in &self.variants {
            s += &format!("| {} |", v.name);
            for o in Outcome::ALL {
                let c = v.overall.outcomes.classes[o.name()];
                s += &format!(
                    " {} ({:.3}, {:.3}–{:.3}) |",
                    c.runs, c.rate, c.ci95.0, c.ci95.1
                );
            }
            s += "\n";
        }
        s += "\nContact rate (95 % CI) by the fastest obstacle's speed, over all runs:\n\n| variant |";
        for (label, _, _) in SPEED_BANDS {
            s += &format!(" {label} |");
        }
        s += "\n|---|";
        s += &"---|".repeat(SPEED_BANDS.len());
        s += "\n";
        for v in &self.variants {
            s += &format!("| {} |", v.name);
            for (label, _, _) in SPEED_BANDS {
                match v.by_speed.iter().find(|r| r.label == label) {
                    Some(r) => {
                        s += &format!(
                            " {:.3} ({:.3}–{:.3}), n = {} |",
                            r.collision_rate, r.collision_ci95.0, r.collision_ci95.1, r.runs
                        )
                    }
                    None => s += " – |",
                }
            }
            s += "\n";
        }
        if !self.paired.is_empty() {
            s += &format!(
                "\nPaired on the same seeds, against {} (exact McNemar test on the seeds where one collides and the other not):\n\n| variant | seeds | both collide | only {} | only the variant | rate difference | p |\n|---|---|---|---|---|---|---|\n",
                self.baseline, self.baseline
            );
            for p in &self.paired {
                s += &format!(
                    "| {} | {} | {} | {} | {} | {:+.3} | {:.3e} |\n",
                    p.variant,
                    p.seeds,
                    p.both,
                    p.only_baseline,
                    p.only_variant,
                    p.rate_difference,
                    p.p_value
                );
            }
        }
        s
    }
}
