//! The simplified dual neural network, eq. (7)–(8) (Liu & Wang 2006):
//! ε du/dt = −FMFᵀu + g(FMFᵀu − u + Fs) − Fs, θ̇ = MFᵀu + s. One state per row of
//! F = [L; I]: n + p states for p obstacle rows. Integrated by explicit Euler.

use super::network::{Network, NetworkSettings, conclude};
use super::null_space::null_space;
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

/// M and s of eq. (8) in the general form, M = Q⁻¹ − Q⁻¹Aᵀ(AQ⁻¹Aᵀ)⁻¹AQ⁻¹ and
/// s = Q⁻¹Aᵀ(AQ⁻¹Aᵀ)⁻¹b − Mq, kept as M = N Nᵀ: with Q = L Lᵀ and Ã = A L⁻ᵀ, the columns
/// of N = L⁻ᵀ Ñ are an orthonormal basis Ñ of Ã's null space (a Householder QR of
/// Ãᵀ, `null_space.rs`) mapped back. A row f in the span of A then has ‖Nᵀf‖ at rounding level
/// (≈ 1e-16·cond(A)), where forming I − Aᵀ(AAᵀ)⁻¹A leaves ≈ 1e-16·cond(A)² in f M fᵀ
/// (4.8e-12 in an eq. (2) QP with cond(A) = 500, against a threshold of 1e-14).
pub(crate) struct Projection {
    /// N, n × (n − m).
    pub basis: DMatrix<f64>,
    /// s, n.
    pub s: DVector<f64>,
}

/// The [`Projection`] of `qp`; `None` if Q or A Q⁻¹ Aᵀ is singular.
pub(crate) fn projection(qp: &Qp) -> Option<Projection> {
    let (n, m) = (qp.n(), qp.m());
    // L⁻ᵀ as a solve: Q = L Lᵀ.
    let chol = match &qp.cost {
        Some(q) => Some(q.clone().cholesky()?),
        None => None,
    };
    let l_inv_t = |x: DMatrix<f64>| -> DMatrix<f64> {
        match &chol {
            // L has a positive diagonal: the triangular solve exists.
            Some(c) => c.l().transpose().solve_upper_triangular(&x).unwrap_or(x),
            None => x,
        }
    };
    let (basis, mut s) = if m == 0 {
        (l_inv_t(DMatrix::identity(n, n)), DVector::zeros(n))
    } else {
        // Ãᵀ = L⁻¹Aᵀ, n×m.
        let at = match &chol {
            Some(c) => c.l().solve_lower_triangular(&qp.a.transpose())?,
            None => qp.a.transpose(),
        };
        let ns = null_space(&at, &qp.b)?;
        if chol.is_none() {
            (ns.basis, ns.least_norm)
        } else {
            let x = l_inv_t(DMatrix::from_column_slice(n, 1, ns.least_norm.as_slice()));
            (l_inv_t(ns.basis), DVector::from_column_slice(x.as_slice()))
        }
    };
    if !basis
        .as_slice()
        .iter()
        .chain(s.as_slice())
        .all(|v| v.is_finite())
    {
        return None;
    }
    if let Some(q) = &qp.linear {
        // s −= N Nᵀ q
        let t = basis.tr_mul(q);
        s.gemv(-1.0, &basis, &t, 1.0);
    }
    Some(Projection { basis, s })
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
        let Some(Projection { basis, s }) = projection(qp) else {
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
        // F̂ (`Qp::normalized_rows`: each row over its norm, a zero row kept), built
        // directly as rows in columns: the products below are dot products of length n
        // or n − m, too small for a blocked matrix product to pay off.
        let mut ft = qp.f.transpose();
        let (mut lo, mut hi) = (qp.lower.clone(), qp.upper.clone());
        let mut norms = DVector::from_element(p, 1.0);
        for i in 0..p {
            let nrm = ft.column(i).norm();
            if nrm > 0.0 {
                ft.column_mut(i).unscale_mut(nrm);
                lo[i] /= nrm;
                hi[i] /= nrm;
                norms[i] = nrm;
            }
        }
        // W = Nᵀ F̂ᵀ, (n − m)×p: F̂MF̂ᵀ = WᵀW and MF̂ᵀ = N W.
        let mut w = basis.tr_mul(&ft);
        let floor = span::floor(qp);
        for i in 0..p {
            let mi = w.column(i).norm_squared();
            if qp.m() > 0 && mi <= floor {
                // In the span of the task rows: its value is fixed at f̂s.
                if let Some(side) = span::missed_side(ft.column(i).dot(&s), lo[i], hi[i]) {
                    self.u = DVector::zeros(0);
                    return span::verdict(qp, s, i, side, norms[i]);
                }
                // Implied: out of the network (never clipped, so its state stays 0).
                w.column_mut(i).fill(0.0);
                ft.column_mut(i).fill(0.0);
                (lo[i], hi[i]) = (f64::NEG_INFINITY, f64::INFINITY);
                continue;
            }
            // Second scaling in the metric of M: unit diagonal of FMFᵀ (same feasible set).
            if mi > 1e-12 {
                let k = mi.sqrt();
                ft.column_mut(i).unscale_mut(k);
                w.column_mut(i).unscale_mut(k);
                lo[i] /= k;
                hi[i] /= k;
                norms[i] *= k;
            }
        }
        let b = &basis * &w; // MFᵀ, n×p
        let mut g = DMatrix::zeros(p, p); // FMFᵀ = WᵀW, symmetric
        for j in 0..p {
            for i in 0..=j {
                let v = w.column(i).dot(&w.column(j));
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
