//! Farkas certificates of infeasibility, proven on the QP as posed, in exact
//! arithmetic: whichever solver found (λ, μ), "infeasible" means the same thing, and no
//! bound on ‖x‖ is assumed that the QP does not state.

use super::Qp;
use super::exact::ExactSum;
use nalgebra::DVector;
use std::cmp::Ordering;

/// Multipliers of a QP's rows: λ for A x = b, μ for ξ⁻ ≤ F x ≤ ξ⁺ (μᵢ > 0 on the lower
/// bound, μᵢ < 0 on the upper). As a Farkas certificate they are a direction, as KKT
/// multipliers the ones of ∇(½xᵀQx + qᵀx) = Aᵀλ + Fᵀμ.
#[derive(Debug, Clone, PartialEq)]
pub struct Multipliers {
    /// λ, one per row of A.
    pub equality: DVector<f64>,
    /// μ, one per row of F.
    pub inequality: DVector<f64>,
}

/// The interval [Lⱼ, Uⱼ] every feasible x has xⱼ in, from the rows of F that are
/// multiples of eⱼ (the rate bounds, in a controller's QP), rounded outward; ±∞ where no
/// row bounds xⱼ.
fn coordinate_box(qp: &Qp) -> Vec<(f64, f64)> {
    let n = qp.n();
    let mut boxes = vec![(f64::NEG_INFINITY, f64::INFINITY); n];
    for i in 0..qp.p() {
        let row = qp.f.row(i);
        let mut nz = (0..n).filter(|&j| row[j] != 0.0);
        let (Some(j), None) = (nz.next(), nz.next()) else {
            continue;
        };
        let (lo, hi) = (qp.lower[i] / row[j], qp.upper[i] / row[j]);
        let (lo, hi) = if row[j] > 0.0 { (lo, hi) } else { (hi, lo) };
        // Each quotient is within half an ulp; one ulp outward is a bound.
        let (lo, hi) = (lo.next_down(), hi.next_up());
        boxes[j].0 = boxes[j].0.max(lo);
        boxes[j].1 = boxes[j].1.min(hi);
    }
    boxes
}

/// True when (λ, μ) proves that no x has A x = b and ξ⁻ ≤ F x ≤ ξ⁺.
///
/// For feasible x, rᵀx = λᵀAx + μᵀFx ≥ λᵀb + Σ_{μᵢ>0} μᵢξ⁻ᵢ + Σ_{μᵢ<0} μᵢξ⁺ᵢ =: gap,
/// with r = Aᵀλ + Fᵀμ; and rᵀx ≤ R := Σⱼ max(rⱼLⱼ, rⱼUⱼ) over the box the single-
/// coordinate rows give (`coordinate_box`). gap > R is impossible for a feasible QP.
/// gap and every rⱼ are summed exactly, so an rⱼ that cancels is exactly zero and
/// needs no bound on xⱼ; R is bounded above and gap below in directed rounding.
pub fn proves_infeasible(qp: &Qp, cert: &Multipliers) -> bool {
    let (lambda, mu) = (&cert.equality, &cert.inequality);
    if lambda.len() != qp.m() || mu.len() != qp.p() {
        return false;
    }
    if !lambda
        .as_slice()
        .iter()
        .chain(mu.as_slice())
        .all(|v| v.is_finite())
    {
        return false;
    }
    let mut gap = ExactSum::new();
    for (l, b) in lambda.iter().zip(qp.b.iter()) {
        gap.add_product(*l, *b);
    }
    for (i, &m) in mu.iter().enumerate() {
        let bound = match m.partial_cmp(&0.0) {
            Some(Ordering::Greater) => qp.lower[i],
            Some(Ordering::Less) => qp.upper[i],
            _ => continue,
        };
        if !bound.is_finite() {
            return false;
        }
        gap.add_product(m, bound);
    }
    let (gap_low, _) = gap.bounds();
    if !(gap_low > 0.0) {
        return false;
    }
    let boxes = coordinate_box(qp);
    // R summed in f64, each term and each partial sum rounded up by an ulp.
    let mut reach = 0.0_f64;
    for (j, &(lo, hi)) in boxes.iter().enumerate() {
        let mut r = ExactSum::new();
        for (i, l) in lambda.iter().enumerate() {
            r.add_product(qp.a[(i, j)], *l);
        }
        for (i, m) in mu.iter().enumerate() {
            r.add_product(qp.f[(i, j)], *m);
        }
        let (r_lo, r_hi) = r.bounds();
        if r_lo == 0.0 && r_hi == 0.0 {
            continue;
        }
        // max over r ∈ [r_lo, r_hi], x ∈ [lo, hi] of r·x: attained at a corner.
        let corners = [r_lo * lo, r_lo * hi, r_hi * lo, r_hi * hi];
        if corners.iter().any(|c| c.is_nan()) {
            // 0 · ∞: a coordinate without a bound on one side and an r whose
            // interval touches 0 — no proof from it.
            return false;
        }
        let term = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        reach = (reach + term.next_up()).next_up();
        if reach == f64::INFINITY {
            return false;
        }
    }
    gap_low > reach
}

/// A certificate built from a solver's approximate direction (λ, μ), proven by
/// [`proves_infeasible`]: the direction as given, then with each entry replaced by the
/// nearest fraction of small denominator relative to the largest (a direction that
/// should cancel exactly, e.g. μ = (1, −1) on two parallel rows, often does only after
/// that), with λ re-fitted (or, when μ is zero, λ cleaned the same way). `None` when neither is a proof.
pub fn certify(qp: &Qp, direction: &Multipliers) -> Option<Multipliers> {
    if proves_infeasible(qp, direction) {
        return Some(direction.clone());
    }
    let scale = direction.equality.amax().max(direction.inequality.amax());
    if !(scale > 0.0) || !scale.is_finite() {
        return None;
    }
    let mu = direction.inequality.map(|v| rational(v / scale));
    // With no inequality part (contradictory equality rows) λ is the direction itself,
    // cleaned; otherwise λ is re-fitted to the cleaned μ.
    let lambda = if mu.iter().all(|v| *v == 0.0) {
        direction.equality.map(|v| rational(v / scale))
    } else {
        equality_fit(qp, &mu).map(rational)
    };
    let cleaned = Multipliers {
        equality: lambda,
        inequality: mu,
    };
    proves_infeasible(qp, &cleaned).then_some(cleaned)
}

/// λ minimizing ‖Aᵀλ + Fᵀμ‖ (least squares by SVD): the equality part of a Farkas
/// combination whose inequality part is μ.
pub fn equality_fit(qp: &Qp, mu: &DVector<f64>) -> DVector<f64> {
    if qp.m() == 0 {
        return DVector::zeros(0);
    }
    let target = -(qp.f.transpose() * mu);
    let at = qp.a.transpose();
    match at.svd(true, true).solve(&target, 1e-14) {
        Ok(l) if l.iter().all(|v| v.is_finite()) => l,
        _ => DVector::zeros(qp.m()),
    }
}

/// The fraction p/q (q ≤ 1000) nearest v when within 1e-9·max(1, |v|) of it, else v;
/// continued fractions.
fn rational(v: f64) -> f64 {
    if !v.is_finite() || v == v.round() {
        return v;
    }
    let (mut h0, mut h1, mut k0, mut k1) = (0.0_f64, 1.0_f64, 1.0_f64, 0.0_f64);
    let mut x = v;
    for _ in 0..20 {
        let a = x.floor();
        (h0, h1) = (h1, a * h1 + h0);
        (k0, k1) = (k1, a * k1 + k0);
        if k1 > 1000.0 {
            break;
        }
        if (h1 / k1 - v).abs() <= 1e-9 * v.abs().max(1.0) {
            return h1 / k1;
        }
        let frac = x - a;
        if frac == 0.0 {
            break;
        }
        x = 1.0 / frac;
    }
    v
}

#[cfg(test)]
mod tests {
    //! Certificates worked out by hand, against the box the rows give and without one.
    use super::*;
    use nalgebra::DMatrix;

    fn qp(f: &[f64], n: usize, lower: &[f64], upper: &[f64]) -> Qp {
        let p = lower.len();
        Qp::new(
            DMatrix::zeros(0, n),
            DVector::zeros(0),
            DMatrix::from_row_slice(p, n, f),
            DVector::from_row_slice(lower),
            DVector::from_row_slice(upper),
        )
        .unwrap()
    }

    fn cert(mu: &[f64]) -> Multipliers {
        Multipliers {
            equality: DVector::zeros(0),
            inequality: DVector::from_row_slice(mu),
        }
    }

    const INF: f64 = f64::INFINITY;

    /// |x₁| ≤ 0.5 as 2x₁ ∈ [−b, b] (b = 1), |x₂| ≤ 0.25, and x₁ + x₂ ≥ 1.2.
    fn boxed(b: f64) -> Qp {
        qp(
            &[2.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            2,
            &[-b, -0.25, 1.2],
            &[b, 0.25, INF],
        )
    }

    #[test]
    fn an_inexact_ray_proves_only_within_the_box_the_rows_give() {
        // μ = (−½, 0, 1): gap = 1.2 − ½·1 = 0.7, r = Fᵀμ = (0, 1), and x₂ ≤ 0.25 gives
        // R = 0.25 < 0.7: a proof. With 2x₁ ∈ [−1.6, 1.6]: gap = 1.2 − 0.8 = 0.4,
        // still > 0.25 — also a proof (the box is per coordinate). With |x₂| ≤ 0.25
        // dropped (x₂ unbounded), r₂ = 1 needs a bound on x₂: no proof.
        let mu = [-0.5, 0.0, 1.0];
        assert!(proves_infeasible(&boxed(1.0), &cert(&mu)));
        assert!(proves_infeasible(&boxed(1.6), &cert(&mu)));
        // 2x₁ ∈ [−2, 2]: gap = 1.2 − 1 = 0.2 < R = 0.25: no proof from this μ
        assert!(!proves_infeasible(&boxed(2.0), &cert(&mu)));
        let unboxed = qp(&[2.0, 0.0, 1.0, 1.0], 2, &[-1.0, 1.2], &[1.0, INF]);
        assert!(!proves_infeasible(&unboxed, &cert(&[-0.5, 1.0])));
    }

    #[test]
    fn an_exact_ray_needs_no_box() {
        // x₁ + x₂ ≥ 1 and x₁ + x₂ ≤ 0, no other row: μ = (1, −1) gives r = 0 exactly
        // and gap = 1 − 0 = 1 > 0.
        let q = qp(&[1.0, 1.0, 1.0, 1.0], 2, &[1.0, -INF], &[INF, 0.0]);
        assert!(proves_infeasible(&q, &cert(&[1.0, -1.0])));
        // wrong signs prove nothing (they would use the infinite bounds)
        assert!(!proves_infeasible(&q, &cert(&[-1.0, 1.0])));
        // a ray that does not quite cancel proves nothing without a box
        assert!(!proves_infeasible(&q, &cert(&[1.0, -(1.0 - 1e-15)])));
        // ... and is cleaned into the exact one
        // (1/√2, −(1/√2 − 1 ulp)): what a normalized network state looks like
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let found = certify(&q, &cert(&[h, -h.next_down()])).unwrap();
        assert_eq!(found.inequality, DVector::from_vec(vec![1.0, -1.0]));
    }

    #[test]
    fn a_feasible_qp_with_nearly_opposite_rows_is_never_proven_infeasible() {
        // x₁ + x₂ ≥ 1 and x₁ + (1 + 1e-6) x₂ ≤ 0: feasible (x = (2e6 + 1, −2e6), say). The
        // natural ray μ = (1, −1) leaves r = (0, −1e-6): x₂ is unbounded, no proof.
        let q = qp(&[1.0, 1.0, 1.0, 1.0 + 1e-6], 2, &[1.0, -INF], &[INF, 0.0]);
        assert!(!proves_infeasible(&q, &cert(&[1.0, -1.0])));
        assert!(certify(&q, &cert(&[1.0, -1.0])).is_none());
        // a feasible point, for the record: x₁ + x₂ = 1, and 1 + 1e-6·x₂ = −1 ≤ 0
        let x = DVector::from_vec(vec![2e6 + 1.0, -2e6]);
        assert!(q.violation(&x) == 0.0);
    }

    #[test]
    fn equality_rows_enter_through_lambda() {
        // x₁ + x₂ = 1 and x₁ + x₂ ≥ 2: λ = −1, μ = 1 give r = −(1, 1) + (1, 1) = 0
        // and gap = λb + μ·2 = −1 + 2 = 1 > 0.
        let q = Qp::new(
            DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            DVector::from_vec(vec![1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            DVector::from_vec(vec![2.0]),
            DVector::from_vec(vec![INF]),
        )
        .unwrap();
        let c = Multipliers {
            equality: DVector::from_vec(vec![-1.0]),
            inequality: DVector::from_vec(vec![1.0]),
        };
        assert!(proves_infeasible(&q, &c));
        // λ fitted from μ alone
        assert_eq!(equality_fit(&q, &c.inequality), c.equality);
        // with the equality satisfiable together (≥ 0.5) there is no proof
        let q2 = Qp {
            lower: DVector::from_vec(vec![0.5]),
            ..q
        };
        assert!(!proves_infeasible(&q2, &c));
    }

    #[test]
    fn small_fractions_are_found() {
        assert_eq!(rational(0.333_333_333_333_333_3), 1.0 / 3.0);
        assert_eq!(rational(-0.5000000000001), -0.5);
        assert_eq!(rational(0.123_456_789), 0.123_456_789);
        assert_eq!(rational(2.0), 2.0);
    }
}
