//! Mass properties of rigid bodies: moving an [`Inertial`] into another frame, and
//! merging several bodies fixed to one another into one.

use super::Inertial;
use nalgebra::{Isometry3, Matrix3, Point3};

impl Inertial {
    /// The same body's mass properties in a frame in which this body's frame sits at
    /// `pose`: the centre of mass moved, the tensor turned, R I Rᵀ (still about the centre
    /// of mass).
    pub(super) fn seen_from(&self, pose: &Isometry3<f64>) -> Inertial {
        let r = pose.rotation.to_rotation_matrix();
        Inertial {
            mass: self.mass,
            com: pose * self.com,
            inertia: r.matrix() * self.inertia * r.matrix().transpose(),
        }
    }

    /// One rigid body made of `parts`, all given in one frame: the masses add, the centre
    /// of mass is their mass-weighted mean, and each tensor is shifted to it by the
    /// parallel-axis theorem, Iᵢ + mᵢ(|dᵢ|² E − dᵢdᵢᵀ) with dᵢ from the common centre to
    /// part i's. Massless parts are left out (their tensors are unused anywhere); `None`
    /// when no part has mass.
    pub(super) fn merged(parts: &[Inertial]) -> Option<Inertial> {
        let massive: Vec<&Inertial> = parts.iter().filter(|p| p.mass > 0.0).collect();
        let mass: f64 = massive.iter().map(|p| p.mass).sum();
        if !(mass > 0.0) {
            return None;
        }
        let com = Point3::from(
            massive
                .iter()
                .map(|p| p.com.coords * p.mass)
                .sum::<nalgebra::Vector3<f64>>()
                / mass,
        );
        let inertia = massive
            .iter()
            .map(|p| {
                let d = p.com - com;
                p.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass
            })
            .sum();
        Some(Inertial { mass, com, inertia })
    }
}
