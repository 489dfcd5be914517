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

#[cfg(test)]
mod tests {
    //! A certificate worked out by hand, checked against the feasible set's box.
    use super::*;
    use nalgebra::DMatrix;

    /// |x₁| ≤ 0.5 as 2x₁ ∈ [−1, 1], |x₂| ≤ 0.25, and x₁ + x₂ ≥ 1.2 (impossible: at
    /// most 0.75). `x1_box` replaces the first row's bounds.
    fn boxed(x1_box: f64) -> Qp {
        Qp::new(
            DMatrix::zeros(0, 2),
            DVector::zeros(0),
            DMatrix::from_row_slice(3, 2, &[2.0, 0.0, 0.0, 1.0, 1.0, 1.0]),
            DVector::from_vec(vec![-x1_box, -0.25, 1.2]),
            DVector::from_vec(vec![x1_box, 0.25, f64::INFINITY]),
        )
        .unwrap()
    }

    #[test]
    fn an_inexact_ray_certifies_only_within_the_box_rows_bound() {
        // μ = (−½, 0, 1): gap = 1.2 − ½ · 1 = 0.7 and r = Fᵀμ = (0, 1), ‖r‖₁ = 1. The
        // box rows give X = max(1/2, 0.25) = 0.5 < 0.7: a proof. With 2x₁ ∈ [−1.6, 1.6]
        // the gap is 1.2 − 0.8 = 0.4 and X = 0.8: no proof from this (μ).
        assert_eq!(coordinate_bound(&boxed(1.0)), 0.5);
        let mu = DVector::from_vec(vec![-0.5, 0.0, 1.0]);
        let none = DVector::zeros(0);
        assert!(certifies_infeasible(&boxed(1.0), &none, &mu));
        assert_eq!(coordinate_bound(&boxed(1.6)), 0.8);
        assert!(!certifies_infeasible(&boxed(1.6), &none, &mu));
        // without the box rows' bound (X = 10⁶) the same ray proves nothing
        let unboxed = Qp::new(
            DMatrix::zeros(0, 2),
            DVector::zeros(0),
            DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 2.0]),
            DVector::from_vec(vec![1.2, f64::NEG_INFINITY]),
            DVector::from_vec(vec![f64::INFINITY, 1.0]),
        )
        .unwrap();
        assert_eq!(coordinate_bound(&unboxed), UNBOUNDED_SCALE);
    }
}
