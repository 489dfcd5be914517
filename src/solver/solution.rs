//! What a solve returns: the answer, how the solve ended, and its figures.

use crate::qp::{Multipliers, Qp, row_violation};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

named_enum! {
    /// How a solve ended.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    pub enum Status("status") {
        /// `x` solves the QP: it passed the independent check (`qp::check_solution`).
        Solved = "solved",
        /// A Farkas certificate, proven on the QP as posed, shows that no x satisfies the
        /// constraints.
        Infeasible = "infeasible",
        /// Neither: the solver stopped at its cap, or its claim failed the check.
        NotConverged = "not_converged",
        /// The QP could not be built (e.g. dependent equality rows, as eq. 2 with two
        /// points on one link): no solver ran, and no certificate says it is infeasible.
        NotBuilt = "not_built",
        /// No QP: the command came from a controller of the user's own
        /// ([`crate::control::RateCommand::rates`]); its rates were sent as given, and only
        /// the judge's verdict on the motion says anything about them.
        NoQp = "no_qp",
    }
}

/// What a solve reports beside the solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// How it ended, after the check.
    pub status: Status,
    /// What the solver itself said; differs from `status` when the check rejected its
    /// answer (a claimed solution or infeasibility it could not confirm).
    pub claimed: Status,
    /// Iterations used (network steps or active-set changes, or interior-point
    /// iterations).
    pub iterations: usize,
    /// The solver's own residual at its stop, in its own (scaled) units; for a solve
    /// that did not claim a solution, the violation.
    pub residual: f64,
    /// The check's largest distance from x to a row's set [x's units]
    /// (`qp::row_violation`). NaN only on a solver's own unchecked claim of a solution
    /// (`SolverKind::build_unchecked`): the check measures it, once.
    pub violation: f64,
    /// The check's relative KKT residual with the solver's multipliers, where it
    /// returned them for a claimed solution.
    pub kkt: Option<f64>,
    /// ½xᵀQx + qᵀx at the returned x.
    pub objective: f64,
}

impl SolveReport {
    /// The report of a step with no solve (`status` says why: not built, or the start).
    pub fn without_solve(status: Status) -> Self {
        SolveReport {
            status,
            claimed: status,
            iterations: 0,
            residual: 0.0,
            violation: 0.0,
            kkt: None,
            objective: 0.0,
        }
    }

    /// The solver's claim (solved or infeasible) was rejected by the check.
    pub fn rejected(&self) -> bool {
        self.claimed != self.status
    }
}

/// A solver's answer. `x` is always finite; it solves the QP only when
/// `report.status` is [`Status::Solved`] (otherwise it is the last iterate, or zero).
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The joint rates (or the QP's variables).
    pub x: DVector<f64>,
    /// How the solve went.
    pub report: SolveReport,
    /// KKT multipliers of a claimed solution, in the QP's own row units, where the
    /// solver has them (λ may be zero: the check fits its own).
    pub multipliers: Option<Multipliers>,
    /// The Farkas direction of a claimed infeasibility (`qp::proves_infeasible`).
    pub certificate: Option<Multipliers>,
}

/// `x` if every entry is finite, else zero: a `Solution`'s x is always finite.
fn finite_or_zero(qp: &Qp, x: DVector<f64>) -> DVector<f64> {
    if x.as_slice().iter().all(|v| v.is_finite()) {
        x
    } else {
        DVector::zeros(qp.n())
    }
}

impl Solution {
    /// A claimed solution with the solver's own residual and its multipliers.
    pub(crate) fn solved(
        qp: &Qp,
        x: DVector<f64>,
        iterations: usize,
        residual: f64,
        multipliers: Option<Multipliers>,
    ) -> Self {
        let x = finite_or_zero(qp, x);
        Solution {
            report: SolveReport {
                status: Status::Solved,
                claimed: Status::Solved,
                iterations,
                residual,
                // Measured once, by the check that decides the claim (`Checked`).
                violation: f64::NAN,
                kkt: None,
                objective: qp.objective(&x),
            },
            x,
            multipliers,
            certificate: None,
        }
    }

    /// A finite answer for a solve that ended with `status`: `x` if finite, else zero.
    pub(crate) fn failed(qp: &Qp, x: DVector<f64>, status: Status, iterations: usize) -> Self {
        let x = finite_or_zero(qp, x);
        let violation = row_violation(qp, &x);
        Solution {
            report: SolveReport {
                status,
                claimed: status,
                iterations,
                residual: violation,
                violation,
                kkt: None,
                objective: qp.objective(&x),
            },
            x,
            multipliers: None,
            certificate: None,
        }
    }

    /// A claimed infeasibility with its Farkas direction.
    pub(crate) fn infeasible(
        qp: &Qp,
        x: DVector<f64>,
        iterations: usize,
        certificate: Option<Multipliers>,
    ) -> Self {
        let mut s = Solution::failed(qp, x, Status::Infeasible, iterations);
        s.certificate = certificate;
        s
    }
}
