//! What a solve returns: the answer, how the solve ended, and its figures.

use crate::qp::Qp;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::fmt;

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
    /// The QP could not be built (e.g. dependent equality rows, as eq. 2 with two
    /// points on one link): no solver ran, and no certificate says it is infeasible.
    NotBuilt,
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Status::Solved => "solved",
            Status::Infeasible => "infeasible",
            Status::NotConverged => "not_converged",
            Status::NotBuilt => "not_built",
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
