//! Joint-rate bounds l ≤ θ̇ ≤ u from velocity limits and position limits.

use crate::robot::JointLimits;

/// Per-joint rate bounds [rad/s or m/s].
#[derive(Debug, Clone, PartialEq)]
pub struct JointRateBounds {
    /// l.
    pub lower: Vec<f64>,
    /// u.
    pub upper: Vec<f64>,
}

impl JointRateBounds {
    /// Velocity limits only: ±v.
    pub fn velocity(limits: &[JointLimits]) -> Self {
        JointRateBounds {
            lower: limits.iter().map(|l| -l.velocity).collect(),
            upper: limits.iter().map(|l| l.velocity).collect(),
        }
    }

    /// Velocity limits tightened so that θ + θ̇·dt stays within the position limits.
    /// A joint already outside its range may not move further out.
    pub fn with_positions(limits: &[JointLimits], q: &[f64], dt: f64) -> Self {
        let mut b = Self::velocity(limits);
        for (j, l) in limits.iter().enumerate() {
            let lo = ((l.lower - q[j]) / dt).max(-l.velocity);
            let hi = ((l.upper - q[j]) / dt).min(l.velocity);
            if lo <= hi {
                b.lower[j] = lo;
                b.upper[j] = hi;
            } else if q[j] > l.upper {
                b.upper[j] = 0.0;
            } else {
                b.lower[j] = 0.0;
            }
        }
        b
    }

    /// Bounds a motor that accelerates at most `accel` (per joint, rad/s² or m/s²) can
    /// deliver from the previous command `prev`: the velocity and position bounds, the
    /// position ones as braking bounds (the joint can still stop before its limit,
    /// |θ̇| ≤ √(2a·room)), intersected with prev ± a·dt. Where the two do not meet, the
    /// hardest braking the window allows. The bounds never cross.
    pub fn deliverable(
        limits: &[JointLimits],
        q: &[f64],
        dt: f64,
        prev: &[f64],
        accel: &[f64],
    ) -> Self {
        let mut b = Self::with_positions(limits, q, dt);
        for (j, l) in limits.iter().enumerate() {
            let a = accel[j];
            let room_up = l.upper - q[j];
            if room_up >= 0.0 {
                b.upper[j] = b.upper[j].min((2.0 * a * room_up).sqrt());
            }
            let room_down = q[j] - l.lower;
            if room_down >= 0.0 {
                b.lower[j] = b.lower[j].max(-(2.0 * a * room_down).sqrt());
            }
            // Outside its range, coming back in one step can ask for more than the
            // joint could brake from before the far limit: then, as beyond reach, it
            // only may not move further out.
            if b.lower[j] > b.upper[j] {
                if q[j] < l.lower {
                    b.lower[j] = 0.0;
                } else {
                    b.upper[j] = 0.0;
                }
            }
            let (w_lo, w_hi) = (prev[j] - a * dt, prev[j] + a * dt);
            if w_lo > b.upper[j] {
                (b.lower[j], b.upper[j]) = (w_lo, w_lo);
            } else if w_hi < b.lower[j] {
                (b.lower[j], b.upper[j]) = (w_hi, w_hi);
            } else {
                b.lower[j] = b.lower[j].max(w_lo);
                b.upper[j] = b.upper[j].min(w_hi);
            }
        }
        b
    }
}
