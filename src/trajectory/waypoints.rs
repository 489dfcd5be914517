//! The walk along timed waypoints shared by tasks (smoothstep) and obstacle motions (linear).

use nalgebra::{Point3, Vector3};

/// Position and velocity at `t` on timed waypoints starting from `p0` at t = 0, held at
/// the last one. `profile` maps the fraction s ∈ [0, 1] of a segment's time to the
/// fraction of its length covered and that fraction's derivative in s (linear: (s, 1)).
pub(crate) fn along_waypoints(
    p0: &Point3<f64>,
    points: &[(f64, Point3<f64>)],
    t: f64,
    profile: impl Fn(f64) -> (f64, f64),
) -> (Point3<f64>, Vector3<f64>) {
    let mut from = (0.0, *p0);
    for &(ti, pi) in points {
        if t < ti {
            let span = ti - from.0;
            let (s, ds) = profile((t - from.0) / span);
            let d = pi - from.1;
            return (from.1 + d * s, d * (ds / span));
        }
        from = (ti, pi);
    }
    (from.1, Vector3::zeros())
}
