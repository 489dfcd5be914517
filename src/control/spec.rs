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
    /// ε of eq. (8) [s]: the network gets dt/ε units of network time per step.
    pub epsilon: f64,
    /// K of ṙe = ṙd + K(rd − re) [1/s].
    pub feedback_gain: f64,
    /// Links checked for critical points (chain indices).
    pub links: Vec<usize>,
}

impl ControllerSpec {
    /// The defaults for `robot`: eq. (5) solved by the SDNN, ε = 1e-6 s, K = 20 /s, every
    /// link with collision shapes but the base checked.
    pub fn for_robot(robot: &Robot) -> Self {
        ControllerSpec {
            scheme: Scheme::Inequality,
            solver: SolverKind::Sdnn,
            params: SchemeParams::default(),
            epsilon: 1e-6,
            feedback_gain: 20.0,
            links: (0..robot.links.len())
                .filter(|&i| i > 0 && !robot.links[i].shapes.is_empty())
                .collect(),
        }
    }
}
