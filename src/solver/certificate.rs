//! Farkas certificates of infeasibility, checked on the original QP so that every
//! solver's "infeasible" means the same thing.

use crate::qp::Qp;
use nalgebra::DVector;

/// Assumed bound on |xⱼ| when the QP has no box row for every coordinate.
const UNBOUNDED_SCALE: f64 = 1e6;

/// Bound X on ‖x‖∞ over the feasible set, from rows of F that are multiples of eⱼ.
fn coordinate_bound(qp: &Qp) -> f64 {
    let n = qp.n();
    let mut bound = vec![f64::INFINITY; n];
    for i in 0..qp.p() {
        let row = qp.f.row(i);
        let nz: Vec<usize> = (0..n).filter(|&j| row[j] != 0.0).collect();
        if let [j] = nz[..] {
            let b = qp.lower[i].abs().max(qp.upper[i].abs()) / row[j].abs();
            bound[j] = bound[j].min(b);
        }
    }
    let x = bound.iter().copied().fold(0.0, f64::max);
    if x.is_finite() { x } else { UNBOUNDED_SCALE }
}

/// True when (λ, μ) proves that no x has A x = b and ξ⁻ ≤ F x ≤ ξ⁺:
/// for feasible x, (Aᵀλ + Fᵀμ)ᵀx = λᵀb + μᵀFx ≥ λᵀb + Σ⁺μᵢξ⁻ᵢ + Σ⁻μᵢξ⁺ᵢ =: gap,
/// and |rᵀx| ≤ ‖r‖₁ X, so gap > ‖r‖₁ X is impossible for feasible QPs.
pub(crate) fn certifies_infeasible(qp: &Qp, lambda: &DVector<f64>, mu: &DVector<f64>) -> bool {
    let scale = lambda.amax().max(mu.amax());
    if !(scale > 0.0) || !scale.is_finite() {
        return false;
    }
    let lambda = lambda / scale;
    let mu = mu / scale;
    let mut gap = lambda.dot(&qp.b);
    for i in 0..qp.p() {
        let m = mu[i];
        if m > 0.0 {
            if !qp.lower[i].is_finite() {
                return false;
            }
            gap += m * qp.lower[i];
        } else if m < 0.0 {
            if !qp.upper[i].is_finite() {
                return false;
            }
            gap += m * qp.upper[i];
        }
    }
    let r = qp.a.transpose() * &lambda + qp.f.transpose() * &mu;
    gap > 1e-9 && gap > r.lp_norm(1) * coordinate_bound(qp)
}
