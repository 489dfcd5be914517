//! One line of `runs.jsonl`: what a finished (or failed) run of one seed recorded, and
//! the run of one seed that makes it.

use super::{ScenarioParams, scenario};
use crate::run::{Contact, ControlTime, Outcome, Summary, run};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::time::Instant;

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
    /// Simulated time off the task, beyond its tolerance \[s\].
    #[serde(default)]
    pub time_off_task: f64,
    /// Largest deviation from the task \[m\] while off it (0 when it was kept).
    #[serde(default)]
    pub worst_task_deviation: f64,
    /// The first contact.
    pub first_contact: Option<Contact>,
    /// Smallest clearance \[m\] (None for a failed run).
    pub min_clearance: Option<f64>,
    /// Largest tracking error \[m\] (None for a failed run).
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
    /// Time in each safe action \[s\].
    #[serde(default)]
    pub safe_action_time: std::collections::BTreeMap<String, f64>,
    /// Longest stretch off the task (a safe action other than none) \[s\].
    #[serde(default)]
    pub longest_off_task: f64,
    /// |rd − re| after the last step \[m\] (None for a failed run).
    #[serde(default)]
    pub final_tracking_error: Option<f64>,
    /// Largest tool orientation error \[rad\] (None for a free orientation or a failed run).
    #[serde(default)]
    pub max_orientation_error: Option<f64>,
    /// Per-step control compute time, median and 99th percentile over the run \[µs\].
    #[serde(default)]
    pub control_time_us: ControlTime,
    /// Per-step measurement time (the distance queries), median and 99th percentile \[µs\].
    #[serde(default)]
    pub measure_time_us: ControlTime,
    /// Wall time of the run \[s\].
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
            row_switches: s.hardest_steps.row_switches,
            max_joint_acceleration: s
                .hardest_steps
                .max_joint_acceleration
                .iter()
                .copied()
                .fold(0.0, f64::max),
            saturated_steps: s.hardest_steps.saturated_steps,
            rate_error_rms: s.hardest_steps.rate_error_rms,
            safe_action_time: s.hardest_steps.safe_action_time.clone(),
            longest_off_task: s.hardest_steps.longest_off_task,
            final_tracking_error: Some(s.final_tracking_error),
            max_orientation_error: s.max_orientation_error,
            control_time_us: s.control_time_us,
            measure_time_us: s.measure_time_us,
            wall_time: wall,
        }
    }

    pub(super) fn failed(
        seed: u64,
        error: String,
        params: Option<ScenarioParams>,
        wall: f64,
    ) -> Self {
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
    run_seed_with(base, seed, &|w| run(w, None))
}

/// Generates the scenario of `seed` and runs its world with `run_world` (a user's
/// controller in the loop, say); the record as [`run_seed`] makes it.
pub fn run_seed_with(
    base: &World,
    seed: u64,
    run_world: &dyn Fn(&World) -> std::io::Result<Summary>,
) -> RunRecord {
    let start = Instant::now();
    let Some(spec) = &base.stress else {
        return RunRecord::failed(seed, "the world has no [stress] table".into(), None, 0.0);
    };
    match scenario(base, spec, seed) {
        Err(e) => RunRecord::failed(seed, e.to_string(), None, start.elapsed().as_secs_f64()),
        Ok(sc) => match run_world(&sc.world) {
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
