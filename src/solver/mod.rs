//! QP solvers behind one trait: the SDNN of the paper (eq. 8), the dual neural network
//! of Zhang & Wang 2004, and Clarabel as the exact reference.

mod certificate;
mod clarabel;
mod dnn;
mod network;
mod sdnn;

pub use clarabel::ClarabelSolver;
pub use dnn::Dnn;
pub use network::NetworkSettings;
pub use sdnn::Sdnn;

use crate::qp::Qp;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Converged to the tolerance: `x` solves the QP.
    Solved,
    /// A certificate shows that no x satisfies the constraints.
    Infeasible,
    /// Stopped at the iteration cap without a solution or a certificate.
    NotConverged,
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Status::Solved => "solved",
            Status::Infeasible => "infeasible",
            Status::NotConverged => "not_converged",
        })
    }
}

/// What a solve reports beside the solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// How it ended.
    pub status: Status,
    /// Iterations used (network steps, or interior-point iterations).
    pub iterations: usize,
    /// KKT residual: max of the constraint violation and the solver's own
    /// optimality residual, in the QP's units.
    pub residual: f64,
    /// ½xᵀQx + qᵀx at the returned x.
    pub objective: f64,
}

/// A solver's answer. `x` is always finite; it solves the QP only when
/// `report.status` is [`Status::Solved`] (otherwise it is the last iterate, or zero).
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The joint rates (or the QP's variables).
    pub x: DVector<f64>,
    /// How the solve went.
    pub report: SolveReport,
}

impl Solution {
    /// A solved answer; `residual` is the solver's own optimality residual, combined
    /// here with the constraint violation of `x`.
    pub(crate) fn solved(qp: &Qp, x: DVector<f64>, iterations: usize, residual: f64) -> Self {
        Solution {
            report: SolveReport {
                status: Status::Solved,
                iterations,
                residual: qp.violation(&x).max(residual),
                objective: qp.objective(&x),
            },
            x,
        }
    }

    /// A finite answer for a solve that failed: `x` if finite, else zero.
    pub(crate) fn failed(qp: &Qp, x: DVector<f64>, status: Status, iterations: usize) -> Self {
        let x = if x.iter().all(|v| v.is_finite()) {
            x
        } else {
            DVector::zeros(qp.n())
        };
        let residual = qp.violation(&x);
        Solution {
            report: SolveReport {
                status,
                iterations,
                residual,
                objective: qp.objective(&x),
            },
            x,
        }
    }
}

/// A QP solver. Network solvers keep their state between calls (warm start).
pub trait Solver: Send {
    /// The name used on the command line and in world files.
    fn name(&self) -> &'static str;
    /// Solves `qp`; never panics on a valid `Qp`, never returns NaN.
    fn solve(&mut self, qp: &Qp) -> Solution;
    /// Forgets any state carried from earlier calls.
    fn reset(&mut self);
}

/// The solvers by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// The simplified dual neural network (the paper's).
    Sdnn,
    /// The dual neural network of Zhang & Wang 2004.
    Dnn,
    /// Clarabel's interior-point method.
    Clarabel,
}

impl SolverKind {
    /// All kinds, in CLI order.
    pub const ALL: [SolverKind; 3] = [SolverKind::Sdnn, SolverKind::Dnn, SolverKind::Clarabel];

    /// A fresh solver of this kind; `settings` apply to the network solvers.
    pub fn build(self, settings: NetworkSettings) -> Box<dyn Solver> {
        match self {
            SolverKind::Sdnn => Box::new(Sdnn::new(settings)),
            SolverKind::Dnn => Box::new(Dnn::new(settings)),
            SolverKind::Clarabel => Box::new(ClarabelSolver::new()),
        }
    }

    /// The CLI / world-file name.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Sdnn => "sdnn",
            SolverKind::Dnn => "dnn",
            SolverKind::Clarabel => "clarabel",
        }
    }
}

impl FromStr for SolverKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SolverKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown solver '{s}'; expected one of: sdnn, dnn, clarabel"))
    }
}

impl fmt::Display for SolverKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
