//! What a run showed, measured on the simulated bodies, and the world's expectations
//! checked against it.

use super::HardestSteps;
use super::verdict::{Outcome, TaskVerdict};
use crate::physics::EngineKind;
use crate::scheme::Scheme;
use crate::solver::SolverKind;
use crate::world::Expect;
use serde::Serialize;
use std::collections::BTreeMap;

/// The first arm–obstacle contact.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct Contact {
    /// Simulated time \[s\].
    pub time: f64,
    /// Link name.
    pub link: String,
    /// Index of the touching shape among the link's collision shapes.
    #[serde(default)]
    pub shape: usize,
    /// The shape as reports name it: index and kind (`physics::shape_label`).
    #[serde(default)]
    pub shape_name: String,
    /// Obstacle name.
    pub obstacle: String,
    /// Penetration depth \[m\] (≥ 0; 0 when the solver held the shapes apart).
    pub depth: f64,
    /// Contact force Rapier applied in that step \[N\] (0 when only the signed distance
    /// showed the touch).
    pub force: f64,
}

/// The first contact between two links of the arm.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct SelfContact {
    /// Simulated time \[s\].
    pub time: f64,
    /// One link's name.
    pub link: String,
    /// Its touching shape (index and kind, `physics::shape_label`).
    #[serde(default)]
    pub shape_name: String,
    /// The other link's name.
    pub other: String,
    /// The other's touching shape.
    #[serde(default)]
    pub other_shape_name: String,
    /// Penetration depth \[m\] (≥ 0).
    pub depth: f64,
}

/// Median and 99th percentile of a per-step wall-clock time over the run's steps \[µs\]:
/// the control step's (`control_time_us`) or the measurement's (`measure_time_us`).
#[derive(Debug, Clone, Copy, Default, Serialize, serde::Deserialize, PartialEq)]
pub struct ControlTime {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
}

impl ControlTime {
    /// The percentiles of per-step `times` [s], in µs (0 without steps).
    pub(super) fn of(mut times: Vec<f64>) -> Self {
        times.sort_unstable_by(f64::total_cmp);
        let at = |q: f64| 1e6 * super::quantile(&times, q).unwrap_or(0.0);
        ControlTime {
            p50: at(0.5),
            p99: at(0.99),
        }
    }
}

/// Smallest clearance overall and per obstacle \[m\].
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize, PartialEq)]
pub struct Clearance {
    /// Over all obstacles.
    pub overall: f64,
    /// Per obstacle name.
    pub per_obstacle: BTreeMap<String, f64>,
}

/// The environment's smallest clearance \[m\], apart from the obstacles': over every
/// `[[environment]]` body and every judged link (pairs of `[judge] ignore` left out).
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct EnvironmentClearance {
    /// Smallest over the environment bodies \[m\] (100, the cap, without any).
    pub min_clearance: f64,
    /// The link it was measured to; absent without environment bodies.
    pub link: Option<String>,
    /// The environment body it was measured to; absent without environment bodies.
    pub body: Option<String>,
    /// Per environment body name \[m\].
    pub per_body: BTreeMap<String, f64>,
}

impl Default for EnvironmentClearance {
    fn default() -> Self {
        EnvironmentClearance {
            min_clearance: crate::control::FAR,
            link: None,
            body: None,
            per_body: BTreeMap::new(),
        }
    }
}

/// One `[expect]` entry and whether it held.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct Expectation {
    /// Which expectation.
    pub name: String,
    /// How the run's figure must compare with `expected`: "=", "≤" or "≥".
    pub relation: String,
    /// The bound or value expected.
    pub expected: f64,
    /// What the run showed.
    pub actual: f64,
    /// Whether it held.
    pub pass: bool,
}

/// Where a run stopped because the engine's state stopped being finite.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct Divergence {
    /// Simulated time of the first non-finite measurement \[s\].
    pub time: f64,
    /// What was not finite.
    pub what: String,
}

named_enum! {
    /// How a run ended.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
    #[serde(rename_all = "snake_case")]
    pub enum RunStatus("run status") {
        /// Every step simulated (or the run is still going).
        #[default]
        Completed = "completed",
        /// The engine's state stopped being finite; the run stopped there.
        Diverged = "diverged",
    }
}

/// What a run showed, measured on the simulated bodies. Its `Default` is a run of no
/// steps with nothing measured (zeros, empty lists, `collision_free` false): a
/// starting point to fill in.
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
pub struct Summary {
    /// World name.
    pub world: String,
    /// Scheme used.
    pub scheme: Scheme,
    /// Solver used.
    pub solver: SolverKind,
    /// Engine that moved the bodies.
    pub engine: EngineKind,
    /// The controller in the loop: "qp" (the world's scheme and solver), or the name of a
    /// user's own ([`crate::control::Controller::name`]).
    pub controller: String,
    /// The caller moved an obstacle or the goal between steps ([`crate::Runner::set_goal`],
    /// [`crate::Runner::steer_obstacle`]): the run is not the world file's scenario alone.
    /// Written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub steered: bool,
    /// The URDF's movable joint names, base to tip: the order of every per-joint list
    /// (and of trace.csv's joint columns).
    pub joints: Vec<String>,
    /// Steps simulated.
    pub steps: usize,
    /// Time step \[s\].
    pub dt: f64,
    /// Safety margin of the controller \[m\].
    pub safety_margin: f64,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Completed, or diverged when the engine's state stopped being finite (the run
    /// then stops, and is neither collision free nor passed).
    pub status: RunStatus,
    /// Where it diverged, if it did.
    pub divergence: Option<Divergence>,
    /// No contact at any step (false for a diverged run).
    pub collision_free: bool,
    /// The first contact, if any.
    pub first_contact: Option<Contact>,
    /// Steps with a contact.
    pub contact_steps: usize,
    /// Deepest penetration \[m\].
    pub max_penetration: f64,
    /// Largest |rd − re| \[m\].
    pub max_tracking_error: f64,
    /// RMS of |rd − re| \[m\].
    pub rms_tracking_error: f64,
    /// |rd − re| after the last step \[m\].
    pub final_tracking_error: f64,
    /// Largest angle of R_d R_eᵀ \[rad\]; `None` (and absent from summary.json) when the
    /// orientation is free.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub max_orientation_error: Option<f64>,
    /// Whether the task was kept within its tolerance, and what leaving it cost.
    pub task: TaskVerdict,
    /// Some guarded pair came within the engaged distance (`[judge] engaged_distance`,
    /// default the safety margin): the run tested the avoidance at all.
    pub engaged: bool,
    /// Time the run first came within the engaged distance \[s\].
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub first_engaged: Option<f64>,
    /// The run in one word: untested, avoided, avoided_off_task, collided,
    /// self_collided or diverged ([`Outcome::of`]).
    pub outcome: Outcome,
    /// Smallest clearances \[m\] over the obstacles (the environment's are in
    /// `environment`).
    pub min_clearance: Clearance,
    /// The environment bodies' smallest clearance, reported apart from the obstacles'
    /// (contacts with them count in `collision_free` as any contact does).
    #[serde(default)]
    pub environment: EnvironmentClearance,
    /// The (link, body) pairs left out of the judging and the avoidance rows (`[judge]
    /// ignore`), as `[link, body]` names.
    #[serde(default)]
    pub ignored_pairs: Vec<[String; 2]>,
    /// No contact in a self-collision pair (links more than one movable joint apart,
    /// apart at the zero pose; signed distance ≤ 0 on the simulated link poses); counted
    /// apart from obstacle contacts.
    pub self_collision_free: bool,
    /// The first self-contact, if any.
    pub first_self_contact: Option<SelfContact>,
    /// Steps with a self-contact.
    pub self_contact_steps: usize,
    /// Smallest distance over the self-collision pairs that came within the measuring
    /// range \[m\] (exact); absent when none did.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub min_self_clearance: Option<f64>,
    /// Steps whose QP was infeasible.
    pub infeasible_steps: usize,
    /// Steps whose solver did not converge.
    pub not_converged_steps: usize,
    /// Steps whose QP could not be built (dependent equality rows).
    pub not_built_steps: usize,
    /// Answers the independent check rejected (`qp::check_solution`,
    /// `qp::proves_infeasible`), over every solve of the run (main QPs and fallbacks): a
    /// solver claimed solved or infeasible and the QP as posed said otherwise. Each
    /// counts its step as not converged and takes the safe action.
    pub rejected_answers: usize,
    /// Steps that fell back to best-effort tracking.
    pub track_steps: usize,
    /// Steps that fell back to avoidance only.
    pub avoid_steps: usize,
    /// Steps that took the relaxed QP (every obstacle row soft, the rate bounds hard).
    pub relax_steps: usize,
    /// Steps that held still.
    pub hold_steps: usize,
    /// Largest ½‖θ̇‖² commanded.
    pub max_objective: f64,
    /// Mean ½‖θ̇‖² commanded.
    pub mean_objective: f64,
    /// Mean solver iterations per step.
    pub mean_iterations: f64,
    /// 99th percentile of the solver iterations per step.
    pub p99_iterations: usize,
    /// Most solver iterations in one step.
    pub max_iterations: usize,
    /// Steps that ran the fallback (avoid-only) QP because the main one was not solved.
    pub fallback_steps: usize,
    /// Mean iterations of the fallback solves (0 when there were none).
    pub fallback_mean_iterations: f64,
    /// Row switches, command jumps, saturation, rate error, time off the task: the
    /// run's hardest steps (flattened into summary.json's top level).
    #[serde(flatten)]
    pub hardest_steps: HardestSteps,
    /// The controller's step \[µs\]: from the sensed measurement and the goal to the
    /// command — Jacobians, critical points, the QP, its solve and check, the fallbacks.
    /// The distance queries are not in it: they run in the engine's measurement.
    pub control_time_us: ControlTime,
    /// The engine's measurement after each step \[µs\]: link and obstacle poses, the
    /// broad phase and every exact link–obstacle and self distance query, touches.
    pub measure_time_us: ControlTime,
    /// Wall-clock time of the run \[s\].
    pub wall_time: f64,
    /// Simulated time / wall time.
    pub realtime_factor: f64,
    /// Each `[expect]` entry.
    pub expectations: Vec<Expectation>,
}

impl Summary {
    /// True when the run completed and every expectation held.
    pub fn passed(&self) -> bool {
        self.divergence.is_none() && self.expectations.iter().all(|e| e.pass)
    }
}

impl Expectation {
    /// A yes/no expectation: the run's flag must equal the world's.
    fn flag(name: &str, expected: bool, actual: bool) -> Self {
        Expectation {
            name: name.into(),
            relation: "=".into(),
            expected: f64::from(u8::from(expected)),
            actual: f64::from(u8::from(actual)),
            pass: expected == actual,
        }
    }

    /// A bound: the run's figure must be ≤ (`upper`) or ≥ the world's.
    fn bound(name: &str, upper: bool, expected: f64, actual: f64) -> Self {
        Expectation {
            name: name.into(),
            relation: if upper { "≤" } else { "≥" }.into(),
            expected,
            actual,
            pass: if upper {
                actual <= expected
            } else {
                actual >= expected
            },
        }
    }
}

pub(super) fn expectations(e: &Expect, s: &Summary) -> Vec<Expectation> {
    let mut out = Vec::new();
    if s.divergence.is_some() {
        out.push(Expectation::flag("finite", true, false));
    }
    if let Some(cf) = e.collision_free {
        out.push(Expectation::flag("collision_free", cf, s.collision_free));
    }
    if let Some(m) = e.max_tracking_error {
        out.push(Expectation::bound(
            "max_tracking_error",
            true,
            m,
            s.max_tracking_error,
        ));
    }
    if let Some(cf) = e.self_collision_free {
        out.push(Expectation::flag(
            "self_collision_free",
            cf,
            s.self_collision_free,
        ));
    }
    if let Some(m) = e.max_orientation_error {
        let actual = s.max_orientation_error.unwrap_or(f64::INFINITY);
        out.push(Expectation::bound("max_orientation_error", true, m, actual));
    }
    if let Some(k) = e.task_kept {
        out.push(Expectation::flag("task_kept", k, s.task.kept));
    }
    if let Some(m) = e.min_clearance {
        out.push(Expectation::bound(
            "min_clearance",
            false,
            m,
            s.min_clearance.overall,
        ));
    }
    if let Some(m) = e.min_environment_clearance {
        out.push(Expectation::bound(
            "min_environment_clearance",
            false,
            m,
            s.environment.min_clearance,
        ));
    }
    out
}
