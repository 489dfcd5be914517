//! The tool's desired orientation R_d(t) and angular velocity ω_d(t): the three task
//! rows Jω θ̇ = ω_d + K·log(R_d R_eᵀ) that make the task m = 6.

use super::task::smoothstep;
use nalgebra::{UnitQuaternion, Vector3};

/// What the task asks of the tool's orientation.
#[derive(Debug, Clone, PartialEq)]
pub enum Orientation {
    /// No orientation rows: the paper's position-only task (m = 3).
    Free,
    /// Keep the tool's start orientation.
    Hold,
    /// Timed target orientations from the start orientation at t = 0, turning about one
    /// fixed world axis between consecutive targets with a smooth start and stop.
    Waypoints(Vec<(f64, UnitQuaternion<f64>)>),
}

impl Orientation {
    /// Desired orientation and angular velocity [rad/s] at `t` given the start
    /// orientation `start`; `None` when the orientation is free.
    pub fn desired(
        &self,
        start: &UnitQuaternion<f64>,
        t: f64,
    ) -> Option<(UnitQuaternion<f64>, Vector3<f64>)> {
        match self {
            Orientation::Free => None,
            Orientation::Hold => Some((*start, Vector3::zeros())),
            Orientation::Waypoints(targets) => {
                let mut from = (0.0, *start);
                for &(ti, ri) in targets {
                    if t < ti {
                        let span = ti - from.0;
                        let (s, ds) = smoothstep((t - from.0) / span);
                        let turn = rotation_error(&ri, &from.1);
                        let now = UnitQuaternion::from_scaled_axis(turn * s) * from.1;
                        return Some((now, turn * (ds / span)));
                    }
                    from = (ti, ri);
                }
                Some((from.1, Vector3::zeros()))
            }
        }
    }
}

/// log(R_target R_actualᵀ) as a world-frame rotation vector \[rad\]: the turn that takes
/// `actual` onto `target`, at most π.
pub fn rotation_error(target: &UnitQuaternion<f64>, actual: &UnitQuaternion<f64>) -> Vector3<f64> {
    (target * actual.inverse()).scaled_axis()
}
