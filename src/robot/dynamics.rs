//! The joint-space inertia of the chain, M(θ) = Σᵢ mᵢ Jvᵢᵀ Jvᵢ + Jωᵢᵀ Rᵢ Iᵢ Rᵢᵀ Jωᵢ, from each
//! link's [`super::Link::inertial`] (off-chain links merged in): what an effort must accelerate.

use super::Robot;
use nalgebra::{DMatrix, Matrix3xX};

impl Robot {
    /// The n×n joint-space inertia matrix at joint positions `q` [kg·m² or kg].
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let f = self.forward(q);
        let n = self.dof();
        let mut m = DMatrix::zeros(n, n);
        for (i, link) in self.links.iter().enumerate() {
            let inert = &link.inertial;
            if !(inert.mass > 0.0) {
                continue;
            }
            let pose = f.links[i];
            let com = pose * inert.com;
            let jv = f.point_jacobian(i, &com);
            let mut jw = Matrix3xX::zeros(n);
            for k in 0..n {
                if f.child[k] > i {
                    break;
                }
                if f.rotary[k] {
                    jw.set_column(k, &f.axes[k]);
                }
            }
            let r = pose.rotation.to_rotation_matrix();
            let world_inertia = r.matrix() * inert.inertia * r.matrix().transpose();
            m += jv.transpose() * &jv * inert.mass + jw.transpose() * world_inertia * &jw;
        }
        m
    }

    /// Per-joint acceleration an actuator can give at `q` [rad/s² or m/s²]: half its
    /// effort over its diagonal inertia, the other half kept for gravity and coupling.
    /// Infinite for a joint that moves no mass.
    pub fn deliverable_acceleration(&self, q: &[f64]) -> Vec<f64> {
        let m = self.mass_matrix(q);
        self.limits()
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let inertia = m[(k, k)];
                if inertia > 0.0 {
                    0.5 * l.effort / inertia
                } else {
                    f64::INFINITY
                }
            })
            .collect()
    }
}
