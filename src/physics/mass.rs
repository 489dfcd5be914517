//! The mass a simulated link body gets, one rule for every physics engine: the URDF's
//! inertial, or for a (nearly) massless link a small stand-in so that the multibody stays
//! regular (MuJoCo refuses moving bodies lighter than 1e-15 kg outright).

use crate::robot::Inertial;
use nalgebra::{Matrix3, Point3};

/// Mass given to links the URDF leaves massless \[kg\].
pub(crate) const MIN_LINK_MASS: f64 = 0.01;
/// Below this a link counts as massless \[kg\].
const MASSLESS: f64 = 1e-9;

/// (mass \[kg\], inertia about the centre of mass [kg·m²], centre of mass in the link
/// frame \[m\]) of the body simulating a link.
pub(crate) fn simulated(inert: &Inertial) -> (f64, Matrix3<f64>, Point3<f64>) {
    if inert.mass > MASSLESS {
        (inert.mass, inert.inertia, inert.com)
    } else {
        (MIN_LINK_MASS, Matrix3::identity() * 1e-6, inert.com)
    }
}
