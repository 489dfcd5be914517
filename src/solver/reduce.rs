//! Dependent equality rows, before a solver's core sees them: every solver here needs A
//! of full row rank, but a QP whose rows repeat or contradict each other is still a QP.
//! Redundant rows are dropped (the rest solved, the answer mapped back); contradictory
//! ones get a Farkas certificate (λ with Aᵀλ = 0, bᵀλ > 0) when one can be proven.

use super::{Solution, Solver};
use crate::qp::{Multipliers, Qp, certify};
use nalgebra::{DMatrix, DVector};

/// A row is kept when its part orthogonal to the rows kept before it is longer than
/// this times the longest row: the rank rule of [`Qp::has_full_row_rank`] (1e-10 of σmax).
const INDEPENDENT: f64 = 1e-10;

/// A solver that takes QPs with dependent equality rows: `inner` solves the independent
/// rows, or the contradiction is certified without it. Full-rank QPs pass unchanged.
pub struct Reducing {
    inner: Box<dyn Solver>,
}

impl std::fmt::Debug for Reducing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reducing")
            .field("solver", &self.inner.name())
            .finish()
    }
}

impl Reducing {
    /// `inner`, taking dependent equality rows.
    pub fn new(inner: Box<dyn Solver>) -> Self {
        Reducing { inner }
    }
}

/// The rows of A kept (independent, in order), and for each dropped row its
/// coefficients on the kept ones (a_i ≈ Σ c_k a_k).
struct Split {
    kept: Vec<usize>,
    dropped: Vec<(usize, DVector<f64>)>,
}

/// Gram–Schmidt over the rows of `a` in order (twice, for orthogonality in floating
/// point), keeping those with a part outside the span of the earlier kept ones.
fn split(a: &DMatrix<f64>) -> Split {
    let (m, n) = a.shape();
    let longest = (0..m).map(|i| a.row(i).norm()).fold(0.0_f64, f64::max);
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut kept = Vec::new();
    let mut dependent = Vec::new();
    for i in 0..m {
        let mut r = a.row(i).transpose();
        for _ in 0..2 {
            for q in &basis {
                r -= q * q.dot(&r);
            }
        }
        let len = r.norm();
        if longest > 0.0 && len > INDEPENDENT * longest && basis.len() < n {
            basis.push(r / len);
            kept.push(i);
        } else {
            dependent.push(i);
        }
    }
    // Coefficients of each dropped row on the kept rows: least squares on A_keptᵀ.
    let at = DMatrix::from_fn(n, kept.len(), |j, k| a[(kept[k], j)]);
    let svd = (!kept.is_empty()).then(|| at.svd(true, true));
    let dropped = dependent
        .into_iter()
        .map(|i| {
            let target = a.row(i).transpose();
            let c = match &svd {
                Some(svd) => svd
                    .solve(&target, 1e-14)
                    .unwrap_or_else(|_| DVector::zeros(kept.len())),
                None => DVector::zeros(0),
            };
            (i, c)
        })
        .collect();
    Split { kept, dropped }
}

/// λ (length m) with λ_i = 1 on dropped row `i`, −c on the kept rows.
fn contradiction(m: usize, kept: &[usize], i: usize, c: &DVector<f64>) -> DVector<f64> {
    let mut lambda = DVector::zeros(m);
    lambda[i] = 1.0;
    for (k, &row) in kept.iter().enumerate() {
        lambda[row] = -c[k];
    }
    lambda
}

/// `qp` with only the equality rows `kept` (validated once, with its cost).
fn with_rows(qp: &Qp, kept: &[usize]) -> Option<Qp> {
    let n = qp.n();
    let a = DMatrix::from_fn(kept.len(), n, |k, j| qp.a[(kept[k], j)]);
    let b = DVector::from_fn(kept.len(), |k, _| qp.b[kept[k]]);
    let (f, lower, upper) = (qp.f.clone(), qp.lower.clone(), qp.upper.clone());
    Qp::with_parts(qp.cost.clone(), qp.linear.clone(), a, b, f, lower, upper).ok()
}

/// Multipliers of the reduced QP as multipliers of the whole one (zero on dropped rows:
/// the same Aᵀλ and bᵀλ).
fn widen(m: usize, kept: &[usize], mut x: Multipliers) -> Multipliers {
    let mut lambda = DVector::zeros(m);
    for (k, &row) in kept.iter().enumerate() {
        lambda[row] = x.equality[k];
    }
    x.equality = lambda;
    x
}

impl Solver for Reducing {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn solve(&mut self, qp: &Qp) -> Solution {
        if qp.has_full_row_rank() {
            return self.inner.solve(qp);
        }
        let m = qp.m();
        let Split { kept, dropped } = split(&qp.a);
        // A dropped row whose right-hand side disagrees with its combination of the kept
        // rows: try its direction as a certificate (proven on the whole QP by the check).
        for (i, c) in &dropped {
            let implied: f64 = kept.iter().enumerate().map(|(k, &r)| c[k] * qp.b[r]).sum();
            let gap = qp.b[*i] - implied;
            if gap != 0.0 {
                let lambda = contradiction(m, &kept, *i, c) * gap.signum();
                let direction = Multipliers {
                    equality: lambda,
                    inequality: DVector::zeros(qp.p()),
                };
                if let Some(proof) = certify(qp, &direction) {
                    return Solution::infeasible(qp, DVector::zeros(qp.n()), 0, Some(proof));
                }
            }
        }
        // Redundant rows (or a contradiction too small to prove): solve the independent
        // rows; the check on the whole QP decides whether x meets the dropped ones.
        let Some(reduced) = with_rows(qp, &kept) else {
            return Solution::failed(qp, DVector::zeros(qp.n()), super::Status::NotConverged, 0);
        };
        let s = self.inner.solve(&reduced);
        let mut whole = Solution::failed(qp, s.x, s.report.status, s.report.iterations);
        whole.report.residual = s.report.residual;
        whole.multipliers = s.multipliers.map(|x| widen(m, &kept, x));
        whole.certificate = s.certificate.map(|x| widen(m, &kept, x));
        whole
    }
}
