//! The hardest steps of a run, counted step by step: how often the active avoidance rows
//! change, how hard the commands jump, whether the motors could follow, and how long the
//! arm was off its task.

use crate::control::{RateCommand, SafeAction, Sensed};
use crate::scheme::Partner;
use serde::Serialize;
use std::collections::BTreeMap;

/// A joint counts as saturated when its measured rate misses the command by more than
/// this [rad/s or m/s]. Rapier 0.36 does not report multibody motor impulses; unsaturated
/// motors were measured to miss by at most 2.4e-4 rad/s in the bundled worlds, saturated
/// ones by 1e-2 and more.
pub const SATURATION_RATE_ERROR: f64 = 1e-3;

/// What one step showed of its hardness (row switches, command jumps, saturation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// The set of (link, obstacle) pairs with rows differs from the last step's.
    pub row_switch: bool,
    /// Largest |Δθ̇_cmd|/dt over the joints [rad/s² or m/s²].
    pub joint_acceleration: f64,
    /// RMS over the joints of commanded − measured rate after the step.
    pub rate_error: f64,
    /// Some joint missed its command by more than [`SATURATION_RATE_ERROR`].
    pub saturated: bool,
}

/// The run's figures of its hardest steps: row switches, command jumps, saturated motors,
/// rate error and time off the task.
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct HardestSteps {
    /// Steps at which the set of active avoidance rows (obstacle and self) changed.
    pub row_switches: usize,
    /// `row_switches` per simulated second.
    pub row_switches_per_second: f64,
    /// Largest |Δθ̇_cmd|/dt per joint over the run [rad/s² or m/s²].
    pub max_joint_acceleration: Vec<f64>,
    /// Steps at which some joint's motor could not follow (see [`SATURATION_RATE_ERROR`]).
    pub saturated_steps: usize,
    /// RMS of commanded − measured joint rates over all steps and joints.
    pub rate_error_rms: f64,
    /// Simulated time spent in each safe action \[s\] (`none`: the main QP was solved).
    pub safe_action_time: BTreeMap<String, f64>,
    /// Longest stretch of consecutive steps with a safe action other than `none` \[s\].
    pub longest_off_task: f64,
}

/// Accumulates [`HardestSteps`] step by step.
#[derive(Debug, Clone)]
pub(super) struct Tally {
    dt: f64,
    prev_rates: Vec<f64>,
    prev_rows: Vec<(usize, Partner)>,
    max_acc: Vec<f64>,
    switches: usize,
    saturated: usize,
    sq_error: f64,
    samples: usize,
    action_steps: BTreeMap<&'static str, usize>,
    stretch: usize,
    longest: usize,
}

impl Tally {
    /// A tally for a run at time step `dt`, the arm starting at `rates`.
    pub(super) fn new(dt: f64, rates: &[f64]) -> Self {
        Tally {
            dt,
            prev_rates: rates.to_vec(),
            prev_rows: Vec::new(),
            max_acc: vec![0.0; rates.len()],
            switches: 0,
            saturated: 0,
            sq_error: 0.0,
            samples: 0,
            action_steps: SafeAction::ALL.iter().map(|a| (a.name(), 0)).collect(),
            stretch: 0,
            longest: 0,
        }
    }

    /// Counts one step: its command and the measurement after it.
    pub(super) fn step(&mut self, c: &RateCommand, after: &Sensed) -> StepMetrics {
        let mut rows: Vec<(usize, Partner)> = c
            .critical_points
            .iter()
            .map(|p| (p.link, p.partner))
            .collect();
        rows.sort_unstable();
        rows.dedup();
        let row_switch = rows != self.prev_rows;
        self.switches += usize::from(row_switch);
        self.prev_rows = rows;
        let mut joint_acceleration: f64 = 0.0;
        for ((m, now), before) in self.max_acc.iter_mut().zip(&c.rates).zip(&self.prev_rates) {
            let a = (now - before).abs() / self.dt;
            *m = m.max(a);
            joint_acceleration = joint_acceleration.max(a);
        }
        self.prev_rates.clone_from(&c.rates);
        let mut sq = 0.0;
        let mut saturated = false;
        for (cmd, got) in c.rates.iter().zip(&after.joint_rates) {
            let e = cmd - got;
            sq += e * e;
            saturated |= e.abs() > SATURATION_RATE_ERROR;
        }
        self.sq_error += sq;
        self.samples += c.rates.len();
        self.saturated += usize::from(saturated);
        *self.action_steps.entry(c.safe_action.name()).or_default() += 1;
        if c.safe_action == SafeAction::None {
            self.stretch = 0;
        } else {
            self.stretch += 1;
            self.longest = self.longest.max(self.stretch);
        }
        StepMetrics {
            row_switch,
            joint_acceleration,
            rate_error: (sq / c.rates.len().max(1) as f64).sqrt(),
            saturated,
        }
    }

    /// The figures over `duration` simulated seconds.
    pub(super) fn finish(self, duration: f64) -> HardestSteps {
        HardestSteps {
            row_switches: self.switches,
            row_switches_per_second: if duration > 0.0 {
                self.switches as f64 / duration
            } else {
                0.0
            },
            max_joint_acceleration: self.max_acc,
            saturated_steps: self.saturated,
            rate_error_rms: (self.sq_error / self.samples.max(1) as f64).sqrt(),
            safe_action_time: self
                .action_steps
                .iter()
                .map(|(k, n)| (k.to_string(), *n as f64 * self.dt))
                .collect(),
            longest_off_task: self.longest as f64 * self.dt,
        }
    }
}
