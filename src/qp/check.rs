//! The independent check of an answer on the QP as posed (its own rows and bounds,
//! before any scaling a solver applies): an x is a solution only when it satisfies every
//! row within [`TOLERANCE`] and, where the solver gave multipliers, the KKT conditions
//! of ½xᵀQx + qᵀx hold with them. Nothing here is shared with the solvers' own
//! stopping rules.

use super::gram::gram_condition_bound;
use super::{Multipliers, Qp};
use nalgebra::DVector;

/// The check's tolerance: the largest distance from x to any row's set (|a x − b|/‖a‖,
/// or a bound's excess over ‖f‖) [x's units, rad/s for joint rates] for ‖x‖∞ up to 1000
/// (beyond, it grows by 1e-9 per unit of ‖x‖∞, for rounding); and the largest relative
/// KKT residual.
pub const TOLERANCE: f64 = 1e-6;

/// What the check measured of one answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolutionCheck {
    /// Largest distance from x to a row's set [x's units] (0 when every row holds).
    pub violation: f64,
    /// What [`SolutionCheck::violation`] may reach for this x.
    pub allowed: f64,
    /// Largest KKT residual, relative (stationarity over the gradient's scale,
    /// multipliers on the wrong side or on a slack row); `None` without multipliers.
    pub kkt: Option<f64>,
}

impl SolutionCheck {
    /// x is accepted as a solution.
    pub fn passes(&self) -> bool {
        self.violation <= self.allowed && self.kkt.is_none_or(|k| k <= TOLERANCE)
    }
}

/// Largest distance from x to the set of one row: |a x − b|/‖a‖ for equalities, the
/// bound excess over ‖f‖ for inequalities (a zero row: its raw excess). Infinite for a
/// non-finite x.
pub fn row_violation(qp: &Qp, x: &DVector<f64>) -> f64 {
    violation_with(qp, x, &f_norms(qp))
}

/// ‖fᵢ‖ of every inequality row of `qp`.
fn f_norms(qp: &Qp) -> Vec<f64> {
    (0..qp.p()).map(|i| qp.f.row(i).norm()).collect()
}

/// [`row_violation`] with the inequality rows' norms `norms` given (the check needs
/// them twice: here and in the KKT residual).
fn violation_with(qp: &Qp, x: &DVector<f64>, norms: &[f64]) -> f64 {
    if !x.as_slice().iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let mut worst = 0.0_f64;
    // A x and F x as two products (a row view times x would be a 1×1 matrix per row).
    let (ax, fx) = (&qp.a * x, &qp.f * x);
    for i in 0..qp.m() {
        let r = ax[i] - qp.b[i];
        worst = worst.max(per_norm(r.abs(), qp.a.row(i).norm()));
    }
    for (i, &norm) in norms.iter().enumerate().take(qp.p()) {
        let v = fx[i];
        let excess = (qp.lower[i] - v).max(v - qp.upper[i]).max(0.0);
        worst = worst.max(per_norm(excess, norm));
    }
    worst
}

fn per_norm(excess: f64, norm: f64) -> f64 {
    if norm > 0.0 { excess / norm } else { excess }
}

/// Checks `x` (with the solver's `multipliers`, if any) on `qp`.
///
/// KKT: with μ given, λ is fitted here (least squares of the stationarity equation by a
/// QR of Aᵀ), so the test is that some λ makes Qx + q = Aᵀλ + Fᵀμ; its residual is
/// relative to S = 1 + ‖Qx + q‖∞ + maxᵢ |μᵢ|·‖fᵢ‖. A multiplier on a bound that is
/// infinite, or on a row away from its bound, adds |μᵢ|‖fᵢ‖/S times the row's distance
/// from that bound over (1 + ‖x‖∞).
pub fn check_solution(
    qp: &Qp,
    x: &DVector<f64>,
    multipliers: Option<&Multipliers>,
) -> SolutionCheck {
    let xmax = x.amax();
    let allowed = TOLERANCE * (1.0 + 1e-3 * (xmax - 1000.0).max(0.0));
    let norms = f_norms(qp);
    let violation = if x.len() == qp.n() {
        violation_with(qp, x, &norms)
    } else {
        f64::INFINITY
    };
    let kkt = multipliers.map(|m| kkt_residual(qp, x, &m.inequality, &norms));
    SolutionCheck {
        violation,
        allowed,
        kkt,
    }
}

/// λ minimizing ‖Aᵀλ − g‖: by the normal equations A Aᵀ λ = A g where A Aᵀ is well
/// conditioned (‖(AAᵀ)⁻¹‖_F‖AAᵀ‖_F ≤ 1e8, so rounding costs at most ~1e-8 of ‖g‖),
/// otherwise by a QR of Aᵀ, and by an SVD (singular values below 1e-10 of the largest
/// dropped) where A has dependent rows: more rows than columns, or a pivot of R below
/// 1e-10 of the largest.
fn least_squares(a: &nalgebra::DMatrix<f64>, g: &DVector<f64>) -> DVector<f64> {
    if gram_condition_bound(a).is_some_and(|bound| bound <= 1e8)
        && let Some(c) = (a * a.transpose()).cholesky()
    {
        return c.solve(&(a * g));
    }
    if a.nrows() <= a.ncols() {
        let qr = a.transpose().qr();
        let r = qr.r();
        let pivots = r.diagonal().abs();
        if pivots.min() > 1e-10 * pivots.max() {
            let rhs = qr.q().tr_mul(g);
            if let Some(l) = r.solve_upper_triangular(&rhs) {
                return l;
            }
        }
    }
    let svd = a.transpose().svd(true, true);
    let eps = 1e-10 * svd.singular_values.max();
    svd.solve(g, eps)
        .unwrap_or_else(|_| DVector::zeros(a.nrows()))
}

/// The relative KKT residual of x with inequality multipliers μ (see [`check_solution`]).
fn kkt_residual(qp: &Qp, x: &DVector<f64>, mu: &DVector<f64>, norms: &[f64]) -> f64 {
    if mu.len() != qp.p() || x.len() != qp.n() || !mu.as_slice().iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let mut grad = qp.cost_times(x);
    if let Some(q) = &qp.linear {
        grad += q;
    }
    let scale = 1.0
        + grad.amax()
        + mu.iter()
            .zip(norms)
            .map(|(m, n)| m.abs() * n)
            .fold(0.0, f64::max);
    // g = Qx + q − Fᵀμ must lie in the range of Aᵀ.
    let mut g = grad;
    g.gemv_tr(-1.0, &qp.f, mu, 1.0);
    let stationarity = if qp.m() == 0 {
        g.amax()
    } else {
        (&g - qp.a.tr_mul(&least_squares(&qp.a, &g))).amax()
    };
    let mut worst = stationarity / scale;
    let xscale = 1.0 + x.amax();
    for i in 0..qp.p() {
        let m = mu[i];
        if m == 0.0 || norms[i] == 0.0 {
            continue;
        }
        let weight = m.abs() * norms[i] / scale;
        let bound = if m > 0.0 { qp.lower[i] } else { qp.upper[i] };
        let residual = if bound.is_finite() {
            let v = (qp.f.row(i) * x)[0];
            weight * ((v - bound).abs() / norms[i]) / xscale
        } else {
            weight
        };
        worst = worst.max(residual);
    }
    worst
}

#[cfg(test)]
mod tests {
    //! Answers worked out by hand: min ½‖x‖² s.t. x₁ + x₂ = 1, x₁ ≥ 0.7 has x = (0.7,
    //! 0.3), μ = (0.4) on the bound (∇ = x = λ(1, 1) + μ(1, 0): λ = 0.3, μ = 0.4).
    use super::*;
    use nalgebra::DMatrix;

    fn example() -> Qp {
        Qp::new(
            DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            DVector::from_vec(vec![1.0]),
            DMatrix::from_row_slice(1, 2, &[2.0, 0.0]),
            DVector::from_vec(vec![1.4]),
            DVector::from_vec(vec![f64::INFINITY]),
        )
        .unwrap()
    }

    fn mult(mu: f64) -> Multipliers {
        Multipliers {
            equality: DVector::zeros(1),
            inequality: DVector::from_vec(vec![mu]),
        }
    }

    #[test]
    fn the_optimum_passes_with_its_multiplier() {
        // the row is 2x₁ ≥ 1.4, so its multiplier is 0.4/2 = 0.2
        let x = DVector::from_vec(vec![0.7, 0.3]);
        let c = check_solution(&example(), &x, Some(&mult(0.2)));
        assert!(c.passes(), "{c:?}");
        assert!(c.violation < 1e-15 && c.kkt.unwrap() < 1e-15, "{c:?}");
    }

    #[test]
    fn violations_are_measured_in_x_units_per_row() {
        // x₁ = 0.7 − 1e-5: the row 2x₁ ≥ 1.4 misses by 2e-5, 1e-5 in x₁'s units; the
        // equality x₁ + x₂ = 1 holds.
        let x = DVector::from_vec(vec![0.7 - 1e-5, 0.3 + 1e-5]);
        let c = check_solution(&example(), &x, None);
        assert!((c.violation - 1e-5).abs() < 1e-12, "{c:?}");
        assert!(!c.passes());
        // 1e-7 off passes
        let x = DVector::from_vec(vec![0.7 - 1e-7, 0.3 + 1e-7]);
        assert!(check_solution(&example(), &x, None).passes());
        // the equality missed by 2e-6 (√2·1e-6 from the line... |x₁ + x₂ − 1|/√2)
        let x = DVector::from_vec(vec![0.7, 0.3 + 2e-6]);
        let c = check_solution(&example(), &x, None);
        assert!((c.violation - 2e-6 / 2f64.sqrt()).abs() < 1e-12, "{c:?}");
        assert!(!c.passes());
    }

    #[test]
    fn a_feasible_point_that_is_not_optimal_fails_on_its_multipliers() {
        // x = (0.8, 0.2) is feasible, but no λ, μ ≥ 0 with μ on an active row make it
        // stationary: with μ = 0.2 the row is slack by 0.1 (weight 0.4/S).
        let x = DVector::from_vec(vec![0.8, 0.2]);
        let c = check_solution(&example(), &x, Some(&mult(0.2)));
        assert_eq!(c.violation, 0.0);
        assert!(!c.passes(), "{c:?}");
        // with μ = 0 it is not stationary: ∇ = (0.8, 0.2) is not a multiple of (1, 1)
        let c = check_solution(&example(), &x, Some(&mult(0.0)));
        assert!(c.kkt.unwrap() > 0.1, "{c:?}");
        // the wrong sign at the optimum: μ < 0 would sit on the infinite upper bound
        let x = DVector::from_vec(vec![0.7, 0.3]);
        let c = check_solution(&example(), &x, Some(&mult(-0.2)));
        assert!(!c.passes(), "{c:?}");
    }

    #[test]
    fn non_finite_answers_never_pass() {
        let x = DVector::from_vec(vec![f64::NAN, 0.3]);
        assert!(!check_solution(&example(), &x, None).passes());
        let x = DVector::from_vec(vec![0.7, 0.3]);
        assert!(!check_solution(&example(), &x, Some(&mult(f64::INFINITY))).passes());
    }
}
