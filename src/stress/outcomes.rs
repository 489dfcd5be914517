//! What a set of runs tested: each outcome class with its share and Wilson interval, and
//! the contact rate over the engaged runs beside the rate over all runs — so a sweep's
//! headline does not count runs in which no obstacle ever came near the arm.

use super::{RunRecord, wilson};
use crate::run::Outcome;
use serde::Serialize;
use std::collections::BTreeMap;

/// A count among runs, as a share with its 95 % Wilson interval.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Share {
    /// Runs counted.
    pub runs: usize,
    /// runs / the set's size (0 for an empty set).
    pub rate: f64,
    /// 95 % Wilson interval of `rate`.
    pub ci95: (f64, f64),
}

impl Share {
    /// `k` of `n`.
    pub fn of(k: usize, n: usize) -> Self {
        Share {
            runs: k,
            rate: if n > 0 { k as f64 / n as f64 } else { 0.0 },
            ci95: wilson(k, n),
        }
    }
}

/// The outcome classes of a set of finished runs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Outcomes {
    /// Every class (`untested`, `avoided`, `avoided_off_task`, `collided`,
    /// `self_collided`, `diverged`), zero counts included; they sum to the runs.
    pub classes: BTreeMap<&'static str, Share>,
    /// Runs in which some guarded pair came within the engaged distance.
    pub engaged: usize,
    /// Runs with a contact of any kind (obstacle, self, or diverged) over the engaged
    /// runs: the rate of what was tested.
    pub engaged_contact: Share,
    /// Runs that were engaged and kept their task without a contact (`avoided`), over
    /// the engaged runs.
    pub engaged_avoided: Share,
}

impl Outcomes {
    /// The classes of `runs` (finished runs only).
    pub fn of(runs: &[&RunRecord]) -> Self {
        let n = runs.len();
        let mut counts: BTreeMap<Outcome, usize> = Outcome::ALL.iter().map(|o| (*o, 0)).collect();
        for r in runs {
            *counts.entry(r.outcome()).or_default() += 1;
        }
        let engaged: Vec<&&RunRecord> = runs
            .iter()
            .filter(|r| r.outcome() != Outcome::Untested)
            .collect();
        let e = engaged.len();
        let contacts = engaged.iter().filter(|r| r.contact()).count();
        let avoided = counts[&Outcome::Avoided];
        Outcomes {
            classes: counts
                .into_iter()
                .map(|(o, k)| (o.name(), Share::of(k, n)))
                .collect(),
            engaged: e,
            engaged_contact: Share::of(contacts, e),
            engaged_avoided: Share::of(avoided, e),
        }
    }

    /// The count of one class.
    pub fn count(&self, o: Outcome) -> usize {
        self.classes.get(o.name()).map_or(0, |s| s.runs)
    }
}
