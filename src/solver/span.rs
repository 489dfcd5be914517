//! Inequality rows that lie in the span of the equality rows (an obstacle row of a
//! point whose Jacobian the task rows already fix, e.g. a ball about the tool's
//! origin): on A x = b such a row's value is fixed, f x = f s, so no multiplier can move
//! it — the network's metric gives it f M fᵀ ≈ 0, and a polish solves for a multiplier
//! near 10¹⁵ whose x misses the task rows. These rows are decided before any network
//! step: satisfied, the row is implied and left out; violated, the QP is infeasible
//! (the row and the task rows are the certificate).

use super::Solution;
use crate::qp::{Multipliers, Qp, certify, equality_fit};
use nalgebra::DVector;

/// A unit row whose f M fᵀ is at most this share of f Q⁻¹ fᵀ counts as in the span of
/// the equality rows: its component off that span is below 1e-7 of its norm (rows that
/// are in the span exactly come out near 1e-16).
const SPAN: f64 = 1e-14;

/// How far [x's units] a row in the span may sit outside its bounds at x = s and still
/// count as satisfied (its value varies over A x = b by at most √SPAN·‖x − s‖).
const SLACK: f64 = 1e-9;

/// The threshold on f̂ M f̂ᵀ for unit rows of `qp`: [`SPAN`] times a lower bound of
/// f̂ Q⁻¹ f̂ᵀ (1 for Q = I, 1/‖Q‖_F otherwise).
pub(crate) fn floor(qp: &Qp) -> f64 {
    SPAN / qp.cost.as_ref().map_or(1.0, |q| q.norm().max(1e-300))
}

/// Which bound a row in the span misses at its fixed value `value` (unit-row units):
/// `Some(1.0)` below its lower bound, `Some(-1.0)` above its upper, `None` when it holds.
pub(crate) fn missed_side(value: f64, lo: f64, hi: f64) -> Option<f64> {
    if value < lo - SLACK {
        Some(1.0)
    } else if value > hi + SLACK {
        Some(-1.0)
    } else {
        None
    }
}

/// The verdict on a QP whose row `row` (original norm `norm`) lies in the span of the
/// equality rows and misses its bound on `side`: infeasible with the certificate
/// μ = side·e_row/norm and its fitted λ when that proof holds on the QP as posed,
/// otherwise not converged. `x` is the answer reported (the task's least-norm rates).
pub(crate) fn verdict(qp: &Qp, x: DVector<f64>, row: usize, side: f64, norm: f64) -> Solution {
    let mut mu = DVector::zeros(qp.p());
    mu[row] = side / norm;
    let direction = Multipliers {
        equality: equality_fit(qp, &mu),
        inequality: mu,
    };
    match certify(qp, &direction) {
        Some(proof) => Solution::infeasible(qp, x, 0, Some(proof)),
        None => Solution::failed(qp, x, super::Status::NotConverged, 0),
    }
}
