//! The simplified dual neural network, eq. (7)–(8) (Liu & Wang 2006):
//! ε du/dt = −FMFᵀu + g(FMFᵀu − u + Fs) − Fs, θ̇ = MFᵀu + s. One state per row of
//! F = [L; I]: n + p states for p obstacle rows. Integrated by explicit Euler.

use super::network::{Network, NetworkSettings, conclude};
use super::span;
use super::{Solution, Solver, Status};
use crate::qp::{Multipliers, Qp, certify, equality_fit};
use nalgebra::{DMatrix, DVector};

/// The SDNN solver. Its state u persists between calls (warm start) while the
/// number of inequality rows stays the same.
#[derive(Debug)]
pub struct Sdnn {
    settings: NetworkSettings,
    u: DVector<f64>,
}

/// M and s of eq. (8) in the general form: M = Q⁻¹ − Q⁻¹Aᵀ(AQ⁻¹Aᵀ)⁻¹AQ⁻¹,
/// s = Q⁻¹Aᵀ(AQ⁻¹Aᵀ)⁻¹b − Mq. `None` if AQ⁻¹Aᵀ is singular.
pub(crate) fn projection(qp: &Qp) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let n = qp.n();
    let qinv = match &qp.cost {
        Some(q) => Some(q.clone().cholesky()?.inverse()),
        None => None,
    };
    let mut m = qinv.clone().unwrap_or_else(|| DMatrix::identity(n, n));
    let mut s = DVector::zeros(n);
    if qp.m() > 0 {
        let qa = match &qinv {
            Some(qinv) => qinv * qp.a.transpose(), // Q⁻¹Aᵀ, n×m
            None => qp.a.transpose(),
        };
        let aqa = &qp.a * &qa; // AQ⁻¹Aᵀ
        let chol = aqa.cholesky()?;
        let k = chol.solve(&qa.transpose()); // (AQ⁻¹Aᵀ)⁻¹AQ⁻¹, m×n
        m.gemm(-1.0, &qa, &k, 1.0);
        s = k.transpose() * &qp.b;
    }
    if let Some(q) = &qp.linear {
        s -= &m * q;
    }
    Some((m, s))
}

impl Sdnn {
    /// A solver with these integration settings and a zero state.
    pub fn new(settings: NetworkSettings) -> Self {
        Sdnn {
            settings,
            u: DVector::zeros(0),
        }
    }
}

impl Solver for Sdnn {
    fn name(&self) -> &'static str {
        "sdnn"
    }

    fn reset(&mut self) {
        self.u = DVector::zeros(0);
    }

    fn solve(&mut self, qp: &Qp) -> Solution {
        let Some((m, s)) = projection(qp) else {
            return Solution::failed(qp, DVector::zeros(qp.n()), Status::NotConverged, 0);
        };
        let p = qp.p();
        if p == 0 {
            let none = Multipliers {
                equality: DVector::zeros(qp.m()),
                inequality: DVector::zeros(0),
            };
            return Solution::solved(qp, s, 0, 0.0, Some(none));
        }
        let (f, mut lo, mut hi, mut norms) = qp.normalized_rows();
        // Rows as columns: the products below are p·p dot products of length n, too
        // small for a blocked matrix product to pay off.
        let mut ft = f.transpose();
        let mut b = DMatrix::zeros(qp.n(), p); // MFᵀ, n×p
        let floor = span::floor(qp);
        for i in 0..p {
            b.column_mut(i).gemv(1.0, &m, &ft.column(i), 0.0);
            let mi = ft.column(i).dot(&b.column(i));
            if qp.m() > 0 && mi <= floor {
                // In the span of the task rows: its value is fixed at f̂s.
                if let Some(side) = span::missed_side(ft.column(i).dot(&s), lo[i], hi[i]) {
                    self.u = DVector::zeros(0);
                    return span::verdict(qp, s, i, side, norms[i]);
                }
                // Implied: out of the network (never clipped, so its state stays 0).
                b.column_mut(i).fill(0.0);
                ft.column_mut(i).fill(0.0);
                (lo[i], hi[i]) = (f64::NEG_INFINITY, f64::INFINITY);
                continue;
            }
            // Second scaling in the metric of M: unit diagonal of FMFᵀ (same feasible set).
            if mi > 1e-12 {
                let k = mi.sqrt();
                ft.column_mut(i).unscale_mut(k);
                b.column_mut(i).unscale_mut(k);
                lo[i] /= k;
                hi[i] /= k;
                norms[i] *= k;
            }
        }
        let mut g = DMatrix::zeros(p, p); // FMFᵀ, symmetric
        for j in 0..p {
            for i in 0..=j {
                let v = ft.column(i).dot(&b.column(j));
                g[(i, j)] = v;
                g[(j, i)] = v;
            }
        }
        let d = ft.tr_mul(&s); // Fs
        if !self.settings.warm_start || self.u.len() != p {
            self.u = DVector::zeros(p);
        }
        let net = Network {
            g: &g,
            d: &d,
            lo: &lo,
            hi: &hi,
        };
        // A drift (or the active set's ray) in original row units: u scaled back.
        let mut proof = None;
        let prove = |y: &DVector<f64>| {
            let mu = y.component_div(&norms);
            let direction = Multipliers {
                equality: equality_fit(qp, &mu),
                inequality: mu,
            };
            proof = certify(qp, &direction);
            proof.is_some()
        };
        let run = net.run(&mut self.u, &self.settings, prove);
        let x = &b * &self.u + &s;
        // θ̇ = MF̂ᵀu + s: u are the multipliers of the scaled rows (λ left to the check).
        let multipliers = Multipliers {
            equality: DVector::zeros(qp.m()),
            inequality: self.u.component_div(&norms),
        };
        conclude(qp, &mut self.u, x, run, multipliers, proof)
    }
}
