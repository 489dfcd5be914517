//! The dual neural network of Zhang & Wang (2004), the solver paired with scheme (6):
//! ε du/dt = P(EQ⁻¹Eᵀu − u + d) − (EQ⁻¹Eᵀu + d), x = Q⁻¹(Eᵀu − q), with
//! E = [A; F] and P clipping to [b; ξ⁻], [b; ξ⁺]. One state per row: m + p.

use super::network::{Network, NetworkSettings, conclude};
use super::{Solution, Solver, Status};
use crate::qp::{Multipliers, Qp, certify};
use nalgebra::{DMatrix, DVector};

/// The DNN solver; warm-started like [`super::Sdnn`].
#[derive(Debug)]
pub struct Dnn {
    settings: NetworkSettings,
    u: DVector<f64>,
}

impl Dnn {
    /// A solver with these integration settings and a zero state.
    pub fn new(settings: NetworkSettings) -> Self {
        Dnn {
            settings,
            u: DVector::zeros(0),
        }
    }
}

impl Solver for Dnn {
    fn name(&self) -> &'static str {
        "dnn"
    }

    fn reset(&mut self) {
        self.u = DVector::zeros(0);
    }

    fn solve(&mut self, qp: &Qp) -> Solution {
        let (n, m, p) = (qp.n(), qp.m(), qp.p());
        let qinv = match &qp.cost {
            Some(q) => match q.clone().cholesky() {
                Some(c) => c.inverse(),
                None => return Solution::failed(qp, DVector::zeros(n), Status::NotConverged, 0),
            },
            None => DMatrix::identity(n, n),
        };
        let minus_q = qp
            .linear
            .clone()
            .map(|q| -q)
            .unwrap_or_else(|| DVector::zeros(n));
        let s = &qinv * &minus_q; // x at u = 0
        // E = [Â; F̂] with every row normalized (same feasible set).
        let (f, flo, fhi, fnorms) = qp.normalized_rows();
        let mut e = DMatrix::zeros(m + p, n);
        let mut lo = DVector::zeros(m + p);
        let mut hi = DVector::zeros(m + p);
        let mut norms = DVector::from_element(m + p, 1.0);
        for i in 0..m {
            let nrm = qp.a.row(i).norm();
            e.row_mut(i).copy_from(&(qp.a.row(i) / nrm));
            lo[i] = qp.b[i] / nrm;
            hi[i] = lo[i];
            norms[i] = nrm;
        }
        e.rows_mut(m, p).copy_from(&f);
        lo.rows_mut(m, p).copy_from(&flo);
        hi.rows_mut(m, p).copy_from(&fhi);
        norms.rows_mut(m, p).copy_from(&fnorms);
        let b = &qinv * e.transpose(); // Q⁻¹Eᵀ
        let g = &e * &b;
        let d = &e * &s;
        if !self.settings.warm_start || self.u.len() != m + p {
            self.u = DVector::zeros(m + p);
        }
        let net = Network {
            g: &g,
            d: &d,
            lo: &lo,
            hi: &hi,
        };
        // u scaled back to the rows as posed: λ then μ.
        let split = |y: &DVector<f64>| {
            let y = y.component_div(&norms);
            Multipliers {
                equality: y.rows(0, m).into_owned(),
                inequality: y.rows(m, p).into_owned(),
            }
        };
        let mut proof = None;
        let prove = |y: &DVector<f64>| {
            proof = certify(qp, &split(y));
            proof.is_some()
        };
        let run = net.run(&mut self.u, &self.settings, prove);
        let x = &b * &self.u + &s;
        let multipliers = split(&self.u);
        conclude(qp, &mut self.u, x, run, multipliers, proof)
    }
}
