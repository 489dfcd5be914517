//! Desired end-effector paths rd(t) and their velocities ṙd(t).

use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;

/// An end-effector task, relative to the start position r0.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// The paper's circle: φ(t) = 2π sin²(πt/(2T)),
    /// rd = r0 + [r cos φ − r, r sin φ cos α, r sin φ sin α] (α = tilt about x).
    Circle {
        /// Radius r \[m\].
        radius: f64,
        /// Tilt α of the circle's plane about x \[rad\].
        tilt_x: f64,
        /// Duration T \[s\].
        duration: f64,
    },
    /// A straight line to `to`, smooth start and stop (3s² − 2s³).
    Line {
        /// End point \[m\].
        to: Point3<f64>,
        /// Duration \[s\].
        duration: f64,
    },
    /// Through timed points from r0 at t = 0, smooth between consecutive points.
    Waypoints {
        /// (time \[s\], point \[m\]) in increasing time.
        points: Vec<(f64, Point3<f64>)>,
    },
    /// Stay at r0.
    Hold {
        /// Duration \[s\].
        duration: f64,
    },
}

/// Smooth start and stop 3s² − 2s³ and its derivative in s.
pub(super) fn smoothstep(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    (3.0 * s * s - 2.0 * s * s * s, 6.0 * s - 6.0 * s * s)
}

impl Task {
    /// How long the task lasts \[s\].
    pub fn duration(&self) -> f64 {
        match self {
            Task::Circle { duration, .. }
            | Task::Line { duration, .. }
            | Task::Hold { duration } => *duration,
            Task::Waypoints { points } => points.last().map_or(0.0, |p| p.0),
        }
    }

    /// Desired position and velocity at time `t` (held at the end after the duration).
    pub fn desired(&self, r0: &Point3<f64>, t: f64) -> (Point3<f64>, Vector3<f64>) {
        match self {
            Task::Circle {
                radius: r,
                tilt_x: a,
                duration: big_t,
            } => {
                let t = t.clamp(0.0, *big_t);
                let s = (PI * t / (2.0 * big_t)).sin();
                let phi = 2.0 * PI * s * s;
                let dphi = PI * PI / big_t * (PI * t / big_t).sin();
                let (sp, cp) = phi.sin_cos();
                let p = r0 + Vector3::new(r * cp - r, r * sp * a.cos(), r * sp * a.sin());
                let v = Vector3::new(-r * sp, r * cp * a.cos(), r * cp * a.sin()) * dphi;
                (p, v)
            }
            Task::Line { to, duration } => {
                let (s, ds) = smoothstep(t / duration);
                let d = to - r0;
                (r0 + d * s, d * (ds / duration))
            }
            Task::Waypoints { points } => {
                super::waypoints::along_waypoints(r0, points, t, smoothstep)
            }
            Task::Hold { .. } => (*r0, Vector3::zeros()),
        }
    }
}
