//! The projection network both neural solvers integrate:
//! ε du/dt = g(G u + d − u) − (G u + d), with g clipping to [lo, hi].
//! Explicit Euler in network time τ = h/ε (shared/README §1: stable up to τ ≈ 1.9).

use super::{Solution, Status};
use crate::qp::Qp;
use nalgebra::{DMatrix, DVector};

/// How the networks are integrated digitally.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetworkSettings {
    /// Euler step in network time, τ = h/ε, relative to 1/λmax(G): the step taken is
    /// α = τ/λmax, so τ ≤ 1 converges whatever the rows' scale (dimensionless).
    pub tau: f64,
    /// Stop when ‖g(Gu + d − u) − (Gu + d)‖∞ is below this (scaled rows' units).
    pub tolerance: f64,
    /// Iteration cap per solve.
    pub max_iterations: usize,
    /// Keep u between solves (as the analog circuit would).
    pub warm_start: bool,
    /// Nesterov momentum on the Euler steps (same equilibria, far fewer steps).
    pub accelerate: bool,
}

impl Default for NetworkSettings {
    fn default() -> Self {
        NetworkSettings {
            tau: 1.0,
            tolerance: 1e-10,
            max_iterations: 20_000,
            warm_start: true,
            accelerate: true,
        }
    }
}

/// One network instance: G, d and the clipping bounds.
pub(crate) struct Network<'a> {
    pub g: &'a DMatrix<f64>,
    pub d: &'a DVector<f64>,
    pub lo: &'a DVector<f64>,
    pub hi: &'a DVector<f64>,
}

/// Result of integrating until equilibrium or the cap.
pub(crate) struct Run {
    pub iterations: usize,
    pub residual: f64,
    pub converged: bool,
    /// u(k) − u(k − window) at the end: the divergence direction of an infeasible QP.
    pub drift: Option<DVector<f64>>,
}

impl Network<'_> {
    /// Largest eigenvalue of the symmetric positive semidefinite G: power iteration
    /// from an uneven start (so no eigenvector is missed by symmetry), over-estimated
    /// by 10 % and capped by the Gershgorin bound, which is never below it.
    fn lambda_max(&self) -> f64 {
        let p = self.d.len();
        let gershgorin = (0..p)
            .map(|i| self.g.row(i).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        if gershgorin <= 0.0 {
            return 1.0;
        }
        let mut x = DVector::from_fn(p, |i, _| 1.0 + 0.37 * (i as f64 + 1.0).sin());
        x /= x.norm();
        let mut y = DVector::zeros(p);
        let mut lambda = 0.0;
        for _ in 0..20 {
            y.gemv(1.0, self.g, &x, 0.0);
            lambda = y.norm();
            if lambda <= 0.0 {
                break;
            }
            x.copy_from(&(&y / lambda));
        }
        (1.1 * lambda).min(gershgorin).max(1e-3 * gershgorin)
    }

    /// Integrates from `u` (updated in place). `check` is called with the drift every
    /// `window` steps; it returns true to stop early (an infeasibility certificate).
    ///
    /// One step is explicit Euler of the network in network time, with the state
    /// scaled by the step α = τ/λmax(G): u ← y + α e(y), e(y) = g(Gy + d − y/α) − (Gy + d).
    /// With α = 1 and no momentum this is eq. (8) integrated with h/ε = 1. With
    /// `accelerate`, y carries Nesterov momentum (restarted whenever it points uphill);
    /// the fixed points, and so the equilibria (the QP's KKT points), are unchanged.
    pub fn run(
        &self,
        u: &mut DVector<f64>,
        settings: &NetworkSettings,
        mut check: impl FnMut(&DVector<f64>) -> bool,
    ) -> Run {
        let p = u.len();
        let mut v = DVector::zeros(p);
        let mut y = u.clone();
        let mut next = DVector::zeros(p);
        let window = 256;
        let mut snapshot = u.clone();
        let mut residual = f64::INFINITY;
        let alpha = settings.tau / self.lambda_max().max(1e-12);
        let mut t = 1.0_f64;
        let mut k = 0;
        while k < settings.max_iterations {
            v.copy_from(self.d);
            v.gemv(1.0, self.g, &y, 1.0);
            residual = 0.0;
            for i in 0..p {
                let e = (v[i] - y[i] / alpha).clamp(self.lo[i], self.hi[i]) - v[i];
                residual = residual.max(e.abs());
                next[i] = y[i] + alpha * e;
            }
            k += 1;
            if residual <= settings.tolerance {
                u.copy_from(&y);
                return Run {
                    iterations: k,
                    residual,
                    converged: true,
                    drift: None,
                };
            }
            if settings.accelerate {
                // restart when the step and the momentum disagree
                let uphill: f64 = (0..p).map(|i| (y[i] - next[i]) * (next[i] - u[i])).sum();
                if uphill > 0.0 {
                    t = 1.0;
                }
                let t_next = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
                let beta = (t - 1.0) / t_next;
                for i in 0..p {
                    y[i] = next[i] + beta * (next[i] - u[i]);
                }
                t = t_next;
            } else {
                y.copy_from(&next);
            }
            u.copy_from(&next);
            if k % window == 0 {
                let drift = &*u - &snapshot;
                if check(&drift) {
                    return Run {
                        iterations: k,
                        residual,
                        converged: false,
                        drift: Some(drift),
                    };
                }
                snapshot.copy_from(u);
            }
        }
        Run {
            iterations: k,
            residual,
            converged: false,
            drift: None,
        }
    }
}

/// Turns a finished network run into a [`Solution`] with x = B u + s, and resets the
/// state u when it diverged (infeasible) or stopped being finite.
pub(crate) fn conclude(qp: &Qp, u: &mut DVector<f64>, x: DVector<f64>, run: Run) -> Solution {
    if run.drift.is_some() || !u.iter().all(|v| v.is_finite()) {
        *u = DVector::zeros(u.len());
    }
    if run.drift.is_some() {
        Solution::failed(qp, x, Status::Infeasible, run.iterations)
    } else if !run.converged {
        Solution::failed(qp, x, Status::NotConverged, run.iterations)
    } else {
        Solution::solved(qp, x, run.iterations, run.residual)
    }
}
