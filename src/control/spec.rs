//! The controller's settings, with their defaults in one place.

use crate::robot::Robot;
use crate::scheme::{Scheme, SchemeParams};
use crate::solver::SolverKind;

/// Controller settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// Which obstacle rows.
    pub scheme: Scheme,
    /// Which QP solver.
    pub solver: SolverKind,
    /// Scheme constants (c, margin, escape speed, obstacle velocity).
    pub params: SchemeParams,
    /// ε of eq. (8) \[s\]: the network gets at most dt/ε Euler steps per control period.
    pub epsilon: f64,
    /// The networks' polish step (exact equilibrium of a settled clipping pattern).
    pub polish: bool,
    /// Nesterov momentum on the networks' Euler steps. With `polish` and `momentum` both
    /// off the SDNN is eq. (8) integrated by explicit Euler.
    pub momentum: bool,
    /// K of ṙe = ṙd + K(rd − re) [1/s].
    pub feedback_gain: f64,
    /// Links checked for critical points (chain indices).
    pub links: Vec<usize>,
    /// Largest |K(rd − re)| [m/s]: the task feedback is scaled down beyond it, so an arm
    /// pushed far off its path asks for a reachable speed and can return.
    pub max_task_speed: f64,
    /// Largest |K·log(R_d R_eᵀ)| [rad/s]: the orientation feedback is scaled down beyond
    /// it, as `max_task_speed` caps the position feedback.
    pub max_task_angular_speed: f64,
    /// Per-joint acceleration the motors can deliver [rad/s² or m/s²]; each step's rate
    /// bounds then stay within reach of the previous command. `None`: unbounded.
    pub max_joint_acceleration: Option<Vec<f64>>,
    /// λ of the best-effort tracking fallback, ½‖Je θ̇ − ṙe‖² + ½λ‖θ̇‖² [m²/rad²].
    pub best_effort_damping: f64,
    /// Rows that keep the arm's own links apart (the measured self pairs, through the
    /// same scheme as the obstacles).
    pub self_collision: bool,
}

impl ControllerSpec {
    /// The defaults for `robot`: eq. (5) solved by the SDNN, ε = 1e-6 s, K = 20 /s, every
    /// link with collision shapes but the base checked, task feedback capped at a tenth
    /// of the tool speed the slowest joint gives at the chain's full length, orientation
    /// feedback capped at 1 rad/s, no
    /// acceleration bound, λ = 1e-3, no self-collision rows.
    pub fn for_robot(robot: &Robot) -> Self {
        let slowest = robot
            .limits()
            .iter()
            .map(|l| l.velocity)
            .fold(f64::INFINITY, f64::min);
        let length: f64 = robot
            .joints()
            .iter()
            .map(|j| j.origin.translation.vector.norm())
            .sum();
        let max_task_speed = if slowest.is_finite() && length > 0.0 {
            0.1 * slowest * length
        } else {
            f64::INFINITY
        };
        ControllerSpec {
            max_task_speed,
            max_task_angular_speed: 1.0,
            max_joint_acceleration: None,
            best_effort_damping: 1e-3,
            self_collision: false,
            scheme: Scheme::Inequality,
            solver: SolverKind::Sdnn,
            params: SchemeParams::default(),
            epsilon: 1e-6,
            polish: true,
            momentum: true,
            feedback_gain: 20.0,
            links: (0..robot.links.len())
                .filter(|&i| i > 0 && !robot.links[i].shapes.is_empty())
                .collect(),
        }
    }
}
