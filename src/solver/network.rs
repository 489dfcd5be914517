//! The projection network both neural solvers integrate:
//! ε du/dt = g(G u + d − u) − (G u + d), with g clipping to [lo, hi].
//! Explicit Euler in network time τ = h/ε (measured stable up to τ ≈ 1.9, divergent at 2.5).

use super::active_set::{self, Outcome};
use super::{Solution, Status};
use crate::qp::{Multipliers, Qp};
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
    pub momentum: bool,
    /// Before integrating, try the start's clipping pattern as exact, then a dual
    /// active-set solve (`active_set.rs`); while integrating, once the clipping
    /// pattern settles, jump to that pattern's exact equilibrium. Each answer is kept
    /// only if it meets the stopping rule (same equilibria, same certificate).
    pub polish: bool,
}

impl Default for NetworkSettings {
    fn default() -> Self {
        NetworkSettings {
            tau: 1.0,
            tolerance: 1e-10,
            max_iterations: 20_000,
            warm_start: true,
            momentum: true,
            polish: true,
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

/// Which bound clips a row at the current iterate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Clip {
    Free,
    Lower,
    Upper,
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
    /// from an uneven start, over-estimated by 10 % and capped by the Gershgorin bound,
    /// which is never below it (and is the estimate if the start is in G's null space).
    fn lambda_max(&self) -> f64 {
        let p = self.d.len();
        let gershgorin = self.gershgorin();
        if gershgorin <= 0.0 {
            return 1.0;
        }
        let mut x = DVector::from_fn(p, |i, _| 1.0 + (0.618_034 * (i as f64 + 1.0)).fract());
        x /= x.norm();
        let mut y = DVector::zeros(p);
        let mut lambda = 0.0;
        for _ in 0..20 {
            y.gemv(1.0, self.g, &x, 0.0);
            lambda = y.norm();
            if lambda <= 0.0 {
                return gershgorin;
            }
            x.copy_from(&y);
            x.unscale_mut(lambda);
        }
        (1.1 * lambda).min(gershgorin)
    }

    /// The Gershgorin bound on λmax(G): cheap, and never below it. G is symmetric, so
    /// each row's sum is taken down its column (contiguous storage).
    fn gershgorin(&self) -> f64 {
        (0..self.d.len())
            .map(|i| {
                self.g
                    .column(i)
                    .as_slice()
                    .iter()
                    .map(|v| v.abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }

    /// The clip of row `i` at argument `w` of g; an equality row (lo = hi) always clips.
    fn clip(&self, i: usize, w: f64) -> Clip {
        if w < self.lo[i] || self.lo[i] == self.hi[i] {
            Clip::Lower
        } else if w > self.hi[i] {
            Clip::Upper
        } else {
            Clip::Free
        }
    }

    /// The equilibrium if the clipping pattern were exact: clipped rows sit on their
    /// bound, (G y + d)ᵢ = boundᵢ, free rows have yᵢ = 0. Returns it with its residual,
    /// or `None` when the clipped rows' block of G is singular.
    fn polish(&self, pattern: &[Clip], alpha: f64) -> Option<(DVector<f64>, f64)> {
        let active: Vec<usize> = (0..pattern.len())
            .filter(|&i| pattern[i] != Clip::Free)
            .collect();
        let na = active.len();
        let mut y = DVector::zeros(pattern.len());
        if na > 0 {
            let block = DMatrix::from_fn(na, na, |r, c| self.g[(active[r], active[c])]);
            let rhs = DVector::from_fn(na, |r, _| {
                let i = active[r];
                let bound = if pattern[i] == Clip::Upper {
                    self.hi[i]
                } else {
                    self.lo[i]
                };
                bound - self.d[i]
            });
            let ya = factor(block)?.solve(&rhs);
            for (r, &i) in active.iter().enumerate() {
                y[i] = ya[r];
            }
        }
        let residual = self.residual(&y, alpha);
        residual.is_finite().then_some((y, residual))
    }

    /// The stopping rule's measure at `y`: ‖g(Gy + d − y/α) − (Gy + d)‖∞.
    fn residual(&self, y: &DVector<f64>, alpha: f64) -> f64 {
        let mut v = self.d.clone();
        v.gemv(1.0, self.g, y, 1.0);
        (0..y.len())
            .map(|i| ((v[i] - y[i] / alpha).clamp(self.lo[i], self.hi[i]) - v[i]).abs())
            .fold(0.0, f64::max)
    }

    /// Integrates from `u` (updated in place). `check` gets the active set's ray or each
    /// 256-step drift; it returns true to stop early (an infeasibility certificate).
    ///
    /// With `polish`, the start's pattern and then the active-set solve are tried
    /// first ([`Network::exact_first`]); otherwise, or when neither is kept, the
    /// Euler steps of [`Network::integrate`] follow.
    pub(crate) fn run(
        &self,
        u: &mut DVector<f64>,
        settings: &NetworkSettings,
        mut check: impl FnMut(&DVector<f64>) -> bool,
    ) -> Run {
        if settings.polish
            && let Some(run) = self.exact_first(u, settings, &mut check)
        {
            return run;
        }
        self.integrate(u, settings, check)
    }

    /// The polish before integrating: the start's clipping pattern (warm: the previous
    /// equilibrium's; cold: all free) as exact, then the active-set solve from u = 0
    /// (one iteration per row it added or dropped). Its answer must meet the stopping
    /// rule, its ray the same certificate as the network's drift; `None` if neither is
    /// kept.
    fn exact_first(
        &self,
        u: &mut DVector<f64>,
        settings: &NetworkSettings,
        check: &mut impl FnMut(&DVector<f64>) -> bool,
    ) -> Option<Run> {
        let p = u.len();
        // The smaller Gershgorin step only makes the acceptance test stricter.
        let alpha = settings.tau / self.gershgorin().max(1e-12);
        let mut v = self.d.clone();
        v.gemv(1.0, self.g, u, 1.0);
        let pattern: Vec<Clip> = (0..p).map(|i| self.clip(i, v[i] - u[i] / alpha)).collect();
        if let Some((polished, r)) = self.polish(&pattern, alpha)
            && r <= settings.tolerance
        {
            u.copy_from(&polished);
            return Some(Run {
                iterations: 1,
                residual: r,
                converged: true,
                drift: None,
            });
        }
        match active_set::solve(self, settings.tolerance) {
            Outcome::Solved(solved, changes) => {
                let r = self.residual(&solved, alpha);
                (r <= settings.tolerance).then(|| {
                    u.copy_from(&solved);
                    Run {
                        iterations: changes.max(1),
                        residual: r,
                        converged: true,
                        drift: None,
                    }
                })
            }
            Outcome::Unbounded(ray, changes) => check(&ray).then(|| Run {
                iterations: changes.max(1),
                residual: f64::INFINITY,
                converged: false,
                drift: Some(ray),
            }),
            Outcome::Failed => None,
        }
    }

    /// Explicit Euler of the network in network time, with the state scaled by the
    /// step α = τ/λmax(G): u ← y + α e(y), e(y) = g(Gy + d − y/α) − (Gy + d). With
    /// α = 1 and no momentum this is eq. (8) integrated with h/ε = 1. With
    /// `momentum`, y carries Nesterov momentum (restarted whenever it points uphill);
    /// the fixed points, and so the equilibria (the QP's KKT points), are unchanged.
    /// With `polish`, a clipping pattern that held for two steps is tried once as
    /// exact (see [`Network::polish`]), kept only if it meets the tolerance.
    fn integrate(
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
        let mut pattern = vec![Clip::Free; p];
        let mut previous = vec![Clip::Free; p];
        let mut tried: Option<Vec<Clip>> = None;
        let mut t = 1.0_f64;
        let mut k = 0;
        while k < settings.max_iterations {
            v.copy_from(self.d);
            v.gemv(1.0, self.g, &y, 1.0);
            residual = 0.0;
            for i in 0..p {
                let w = v[i] - y[i] / alpha;
                pattern[i] = self.clip(i, w);
                let e = w.clamp(self.lo[i], self.hi[i]) - v[i];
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
            let settled = pattern == previous;
            if settings.polish && settled && tried.as_ref() != Some(&pattern) {
                if let Some((polished, r)) = self.polish(&pattern, alpha)
                    && r <= settings.tolerance
                {
                    u.copy_from(&polished);
                    return Run {
                        iterations: k,
                        residual: r,
                        converged: true,
                        drift: None,
                    };
                }
                tried = Some(pattern.clone());
            }
            std::mem::swap(&mut pattern, &mut previous);
            if settings.momentum {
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

/// Below this ratio of the smallest to the largest squared pivot (a condition number
/// above ~10¹⁴) a block of G counts as singular: its solve would be mostly rounding.
const SINGULAR: f64 = 1e-14;

/// The Cholesky factor of a block of G, refused (`None`) when the block is singular or
/// so ill-conditioned ([`SINGULAR`]) that the multipliers it gives cannot be trusted.
pub(crate) fn factor(block: DMatrix<f64>) -> Option<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    let c = block.cholesky()?;
    let l = c.l_dirty();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for i in 0..l.nrows() {
        let d = l[(i, i)] * l[(i, i)];
        lo = lo.min(d);
        hi = hi.max(d);
    }
    (l.nrows() == 0 || lo > SINGULAR * hi).then_some(c)
}

/// Turns a finished network run into a [`Solution`] with x = B u + s (its
/// `multipliers` the state scaled back to the QP's rows, the `proof` found for a drift),
/// and resets the state u when it diverged (infeasible) or stopped being finite.
pub(crate) fn conclude(
    qp: &Qp,
    u: &mut DVector<f64>,
    x: DVector<f64>,
    run: Run,
    multipliers: Multipliers,
    proof: Option<Multipliers>,
) -> Solution {
    if run.drift.is_some() || !u.as_slice().iter().all(|v| v.is_finite()) {
        *u = DVector::zeros(u.len());
    }
    if run.drift.is_some() {
        Solution::infeasible(qp, x, run.iterations, proof)
    } else if !run.converged {
        Solution::failed(qp, x, Status::NotConverged, run.iterations)
    } else {
        Solution::solved(qp, x, run.iterations, run.residual, Some(multipliers))
    }
}

#[cfg(test)]
mod tests {
    //! The network's private steps against values worked out by hand or by an
    //! independent computation written here (`tests/solvers.rs` covers the solvers).
    use super::*;

    fn network<'a>(
        g: &'a DMatrix<f64>,
        d: &'a DVector<f64>,
        lo: &'a DVector<f64>,
        hi: &'a DVector<f64>,
    ) -> Network<'a> {
        Network { g, d, lo, hi }
    }

    #[test]
    fn one_row_lambda_max_is_capped_by_its_gershgorin_bound() {
        // G = [2]: the power iteration finds 2 at once, 1.1 · 2 = 2.2 exceeds the
        // Gershgorin bound 2, which is the estimate.
        let (g, d) = (DMatrix::from_element(1, 1, 2.0), DVector::zeros(1));
        let (lo, hi) = (DVector::from_element(1, 1.0), DVector::from_element(1, 5.0));
        assert_eq!(network(&g, &d, &lo, &hi).lambda_max(), 2.0);
    }

    #[test]
    fn lambda_max_is_the_twenty_step_power_estimate_from_the_golden_start() {
        // G = V diag(1, 0.9, 0.2) Vᵀ with V's columns (1, −1, 1)/√3, (1, 1, 0)/√2 and
        // (1, −1, −2)/√6: close top eigenvalues, so after 20 products the estimate still
        // depends on the start (pinned: it sets the Euler step, so the step counts).
        // Its Gershgorin bound, 7/6, lies above 1.1 λmax: no cap.
        let columns = [
            (1.0, [1.0, -1.0, 1.0], 3f64),
            (0.9, [1.0, 1.0, 0.0], 2.0),
            (0.2, [1.0, -1.0, -2.0], 6.0),
        ];
        let g = columns.iter().fold(DMatrix::zeros(3, 3), |g, (l, v, n)| {
            let v = DVector::from_row_slice(v) / n.sqrt();
            g + *l * &v * v.transpose()
        });
        let gershgorin = (0..3).map(|i| g.row(i).abs().sum()).fold(0.0, f64::max);
        assert!((gershgorin - 7.0 / 6.0).abs() < 1e-15, "{gershgorin}");
        // x₀ᵢ = 1 + frac(0.618034 (i + 1)), written out
        let start = DVector::from_vec(vec![1.618_034, 1.236_068, 1.854_102]);
        let mut x = start.normalize();
        let mut estimate = 0.0;
        for _ in 0..20 {
            let y = &g * &x;
            estimate = y.norm();
            x = y / estimate;
        }
        assert!(estimate < 0.999 && estimate > 0.99, "{estimate}");
        let (d, lo, hi) = (
            DVector::zeros(3),
            DVector::zeros(3),
            DVector::from_element(3, 1.0),
        );
        let lambda = network(&g, &d, &lo, &hi).lambda_max();
        assert!(
            (lambda - 1.1 * estimate).abs() < 1e-13,
            "{lambda} vs {}",
            1.1 * estimate
        );
        // every eigenvector is found: the start has a share of each
        let eig = g.clone().symmetric_eigen();
        for k in 0..3 {
            assert!(eig.eigenvectors.column(k).dot(&start).abs() > 0.05, "{k}");
        }
    }

    /// G = F Fᵀ of three unit rows in the x–y plane at 0°, 60° and −60°: eigenvalues
    /// 1.5, 1.5 and 0 and Gershgorin bound 2, so α = 1/(1.1 · 1.5).
    fn plane() -> DMatrix<f64> {
        let h = 3f64.sqrt() / 2.0;
        let f = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.5, h, 0.0, 0.5, -h, 0.0]);
        &f * f.transpose()
    }

    #[test]
    fn a_pattern_that_held_for_two_steps_is_polished_once_and_kept_if_it_passes() {
        // Rows: r1·x ≥ 1, r2·x ≤ −0.2, 0.1 ≤ r3·x ≤ 10, minimizing ½‖x‖² (d = 0). At
        // the optimum r1 and r2 are on their bounds, x = (1, −0.7/h, 0), r3·x = 1.2:
        // u = (1 − ν/2, ν, 0) with ν = x₂/h = −0.7/0.75. Row 3 starts clipped (0 < 0.1)
        // and is released on the way. Eq. (8) by plain Euler is integrated here, with
        // the clipping pattern of each step; the polished run must stop at the first
        // step whose pattern equals the one before it and is the optimum's
        // (lower, upper, free): an earlier settled pattern is wrong and fails.
        let g = plane();
        let d = DVector::zeros(3);
        let lo = DVector::from_vec(vec![1.0, f64::NEG_INFINITY, 0.1]);
        let hi = DVector::from_vec(vec![f64::INFINITY, -0.2, 10.0]);
        let net = network(&g, &d, &lo, &hi);
        let alpha = 1.0 / (1.1 * 1.5);
        let tolerance = NetworkSettings::default().tolerance;
        let optimum = [Clip::Lower, Clip::Upper, Clip::Free];
        let mut u = DVector::<f64>::zeros(3);
        let mut previous = [Clip::Free; 3];
        let (mut polished_at, mut released, mut steps) = (None, false, 0);
        loop {
            steps += 1;
            let v = &g * &u;
            let mut pattern = [Clip::Free; 3];
            let mut e = DVector::zeros(3);
            for i in 0..3 {
                let w = v[i] - u[i] / alpha;
                pattern[i] = if w < lo[i] {
                    Clip::Lower
                } else if w > hi[i] {
                    Clip::Upper
                } else {
                    Clip::Free
                };
                e[i] = w.clamp(lo[i], hi[i]) - v[i];
            }
            released |= pattern[2] == Clip::Free && u[2] != 0.0;
            if e.amax() <= tolerance {
                break;
            }
            if polished_at.is_none() && pattern == previous && pattern == optimum {
                polished_at = Some(steps);
            }
            previous = pattern;
            u += alpha * e;
            assert!(steps < 100_000);
        }
        let polished_at = polished_at.expect("the optimum's pattern settles before the end");
        assert!(released, "row 3 is released with a nonzero state");
        assert!(polished_at < steps, "{polished_at} vs {steps}");
        let nu = -0.7 / 0.75;
        let exact = DVector::from_vec(vec![1.0 - 0.5 * nu, nu, 0.0]);
        for (polish, expected) in [(false, steps), (true, polished_at)] {
            let settings = NetworkSettings {
                polish,
                momentum: false,
                ..NetworkSettings::default()
            };
            let mut state = DVector::zeros(3);
            let run = net.integrate(&mut state, &settings, |_| false);
            assert!(run.converged, "polish {polish}");
            assert_eq!(run.iterations, expected, "polish {polish}");
            let error = (&state - &exact).amax();
            assert!(
                error < if polish { 1e-12 } else { 1e-9 },
                "polish {polish}: {state}"
            );
        }
    }
}
