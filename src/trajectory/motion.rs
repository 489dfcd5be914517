//! Prescribed motions of kinematic obstacles: position and velocity at time t.

use super::waypoints::along_waypoints;
use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// How a kinematic obstacle moves, starting from its world-file `position` p0.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// p0 + v t.
    Linear {
        /// Velocity [m/s].
        velocity: Vector3<f64>,
    },
    /// An orbit of `radius` about `center` in the plane ⟂ `axis`, one turn per
    /// `period`, starting in the direction of p0 from the center.
    Circle {
        /// Orbit centre \[m\].
        center: Point3<f64>,
        /// Orbit radius \[m\].
        radius: f64,
        /// Time of one turn \[s\].
        period: f64,
        /// Rotation axis (right-handed).
        axis: Unit<Vector3<f64>>,
        /// Unit start direction from the centre (in the orbit plane).
        start: Unit<Vector3<f64>>,
    },
    /// p0 + amplitude · sin(2πt / period).
    Sine {
        /// Amplitude per axis \[m\].
        amplitude: Vector3<f64>,
        /// Period \[s\].
        period: f64,
    },
    /// Piecewise linear through timed points from p0 at t = 0; still after the last.
    Waypoints {
        /// (time \[s\], point \[m\]), increasing in time.
        points: Vec<(f64, Point3<f64>)>,
    },
}

impl Motion {
    /// An orbit of `radius` about `center` in the plane ⟂ `axis`, one turn per `period`,
    /// starting in the direction of `p0` from the centre (any in-plane direction when
    /// `p0` lies on the axis).
    pub fn orbit(
        center: Point3<f64>,
        radius: f64,
        period: f64,
        axis: Unit<Vector3<f64>>,
        p0: &Point3<f64>,
    ) -> Motion {
        let d = p0 - center;
        let inplane = d - axis.into_inner() * axis.dot(&d);
        let start = Unit::try_new(inplane, 1e-9).unwrap_or_else(|| {
            let any = if axis.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            Unit::new_normalize(axis.cross(&any))
        });
        Motion::Circle {
            center,
            radius,
            period,
            axis,
            start,
        }
    }

    /// Position and velocity at time `t` for an obstacle that starts at `p0`.
    pub fn at(&self, p0: &Point3<f64>, t: f64) -> (Point3<f64>, Vector3<f64>) {
        match self {
            Motion::Linear { velocity } => (p0 + velocity * t, *velocity),
            Motion::Circle {
                center,
                radius,
                period,
                axis,
                start,
            } => {
                let w = 2.0 * PI / period;
                let rot = UnitQuaternion::from_axis_angle(axis, w * t);
                let r = rot * (start.into_inner() * *radius);
                (center + r, axis.cross(&r) * w)
            }
            Motion::Sine { amplitude, period } => {
                let w = 2.0 * PI / period;
                (
                    p0 + amplitude * (w * t).sin(),
                    amplitude * (w * (w * t).cos()),
                )
            }
            Motion::Waypoints { points } => along_waypoints(p0, points, t, |s| (s, 1.0)),
        }
    }
}
