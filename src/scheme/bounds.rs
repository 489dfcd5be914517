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
}
