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
    /// position ones as braking bounds ([`braking_rate`]: the joint can still stop before
    /// its limit, braking by a·dt per step), intersected with prev ± a·dt. Where the two
    /// do not meet, the hardest braking the window allows. The bounds never cross.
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
                b.upper[j] = b.upper[j].min(braking_rate(a, dt, room_up));
            }
            let room_down = q[j] - l.lower;
            if room_down >= 0.0 {
                b.lower[j] = b.lower[j].max(-braking_rate(a, dt, room_down));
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

/// The fastest rate [rad/s or m/s] from which a joint commanded step by step (each rate
/// held for `dt`, each step at most `a`·dt slower) still stops within `room`: the rates
/// u, u − a·dt, … cover u·dt/2 + u²/(2a), so u = −a·dt/2 + √((a·dt/2)² + 2a·room). The
/// continuous-time √(2a·room) overshoots by up to about u·dt/2; this one by at most
/// a·dt²/8 (the last step's rate is below a·dt), and, held from step to step, keeps
/// the next step's bound within the window: if u ≤ B(r), then u − a·dt ≤ B(r − u·dt).
/// Written as 2a·room/(a·dt/2 + √(…)) to keep its digits when a·dt is large; a joint
/// that moves no mass (a = ∞) is not limited.
pub fn braking_rate(a: f64, dt: f64, room: f64) -> f64 {
    if !a.is_finite() {
        return f64::INFINITY;
    }
    let h = 0.5 * a * dt;
    let r = 2.0 * a * room;
    if r <= 0.0 {
        return 0.0;
    }
    r / (h + (h * h + r).sqrt())
}
