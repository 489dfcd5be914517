//! What the controller is asked for at one instant: the tool's desired position and
//! velocity, and (unless free) its desired orientation and angular velocity.

use super::{Orientation, Task};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

/// The desired tool motion at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// rd \[m\].
    pub position: Point3<f64>,
    /// ṙd [m/s].
    pub velocity: Vector3<f64>,
    /// R_d and ω_d [rad/s]; `None` when the orientation is free (m = 3).
    pub orientation: Option<(UnitQuaternion<f64>, Vector3<f64>)>,
}

impl Goal {
    /// The goal of `task` and `orientation` at `t`, both relative to the tool's start
    /// pose `start`.
    pub fn at(task: &Task, orientation: &Orientation, start: &Isometry3<f64>, t: f64) -> Self {
        let r0 = Point3::from(start.translation.vector);
        let (position, velocity) = task.desired(&r0, t);
        Goal {
            position,
            velocity,
            orientation: orientation.desired(&start.rotation, t),
        }
    }

    /// A position-only goal (m = 3).
    pub fn position(position: Point3<f64>, velocity: Vector3<f64>) -> Self {
        Goal {
            position,
            velocity,
            orientation: None,
        }
    }
}
