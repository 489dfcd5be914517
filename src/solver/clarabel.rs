//! Clarabel (interior point, pure Rust) as the exact reference solver.

use super::{Solution, Solver, Status};
use crate::qp::{Multipliers, Qp};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

/// Clarabel with tight tolerances (1e-10 gap and feasibility). Stateless.
#[derive(Debug, Default)]
pub struct ClarabelSolver;

impl ClarabelSolver {
    /// A new reference solver.
    pub fn new() -> Self {
        ClarabelSolver
    }
}

/// Dense → CSC, keeping only the upper triangle when `upper` is set (Clarabel's P).
fn csc(m: &DMatrix<f64>, upper: bool) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for j in 0..cols {
        for i in 0..rows {
            if (!upper || i <= j) && m[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(m[(i, j)]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

impl Solver for ClarabelSolver {
    fn name(&self) -> &'static str {
        "clarabel"
    }

    fn reset(&mut self) {}

    fn solve(&mut self, qp: &Qp) -> Solution {
        let n = qp.n();
        let p_mat = qp.cost.clone().unwrap_or_else(|| DMatrix::identity(n, n));
        let q: Vec<f64> = qp
            .linear
            .as_ref()
            .map_or_else(|| vec![0.0; n], |v| v.iter().copied().collect());
        // Rows: A x + s = b, s = 0; then F x + s = ξ⁺ and −F x + s = −ξ⁻, s ≥ 0. `side`
        // keeps which row of F (and which bound, +1 upper, −1 lower) each came from.
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let mut rhs = Vec::new();
        let mut side: Vec<(usize, f64)> = Vec::new();
        for i in 0..qp.m() {
            rows.push(qp.a.row(i).iter().copied().collect());
            rhs.push(qp.b[i]);
        }
        for i in 0..qp.p() {
            if qp.upper[i].is_finite() {
                rows.push(qp.f.row(i).iter().copied().collect());
                rhs.push(qp.upper[i]);
                side.push((i, 1.0));
            }
            if qp.lower[i].is_finite() {
                rows.push(qp.f.row(i).iter().map(|v| -v).collect());
                rhs.push(-qp.lower[i]);
                side.push((i, -1.0));
            }
        }
        let k = rows.len();
        let a = DMatrix::from_fn(k, n, |i, j| rows[i][j]);
        let mut cones = Vec::new();
        if qp.m() > 0 {
            cones.push(SupportedConeT::ZeroConeT(qp.m()));
        }
        if k > qp.m() {
            cones.push(SupportedConeT::NonnegativeConeT(k - qp.m()));
        }
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-10)
            .max_iter(200)
            .build()
            .expect("static Clarabel settings are valid");
        let solver = DefaultSolver::new(
            &csc(&p_mat, true),
            &q,
            &csc(&a, false),
            &rhs,
            &cones,
            settings,
        );
        let mut solver = match solver {
            Ok(s) => s,
            Err(_) => return Solution::failed(qp, DVector::zeros(n), Status::NotConverged, 0),
        };
        solver.solve();
        let sol = &solver.solution;
        let x = DVector::from_column_slice(&sol.x);
        let iterations = sol.iterations as usize;
        let status = match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Status::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                Status::Infeasible
            }
            _ => Status::NotConverged,
        };
        // Clarabel's z (Px + q + Aᵀz = 0, or the ray of an infeasibility) in this
        // crate's signs: λ = −z_eq, μᵢ = z_lower − z_upper.
        let m = qp.m();
        let multipliers = (sol.z.len() == m + side.len()).then(|| {
            let mut mu = DVector::zeros(qp.p());
            for (k, &(i, s)) in side.iter().enumerate() {
                mu[i] -= s * sol.z[m + k];
            }
            Multipliers {
                equality: DVector::from_fn(m, |i, _| -sol.z[i]),
                inequality: mu,
            }
        });
        if status == Status::Infeasible {
            return Solution::infeasible(qp, x, iterations, multipliers);
        }
        if status != Status::Solved || !x.iter().all(|v| v.is_finite()) {
            return Solution::failed(qp, x, status, iterations);
        }
        Solution::solved(qp, x, iterations, sol.r_dual.abs(), multipliers)
    }
}
