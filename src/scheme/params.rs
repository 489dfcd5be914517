//! The constants of the obstacle rows and the safety-margin gate.

use super::CriticalPoint;
use nalgebra::Vector3;

/// Constants of the obstacle rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchemeParams {
    /// c of eq. (5) [m²/s]: |OC| d|OC|/dt ≥ c while a point is active.
    pub c: f64,
    /// Escape speed of eq. (2) at zero clearance [m/s]; it falls linearly to 0 at the margin.
    pub escape_speed: f64,
    /// Safety margin [m]: surface clearance below which a point is active.
    pub safety_margin: f64,
    /// Feed each obstacle's velocity vO into its rows.
    pub obstacle_velocity: bool,
}

impl Default for SchemeParams {
    fn default() -> Self {
        SchemeParams {
            c: 5e-4,
            escape_speed: 0.05,
            safety_margin: 0.04,
            obstacle_velocity: true,
        }
    }
}

impl SchemeParams {
    /// Whether a critical point at signed clearance `distance` [m] gets rows: inside the
    /// safety margin. The one place the margin gates the rows.
    pub fn is_active(&self, distance: f64) -> bool {
        distance < self.safety_margin
    }

    /// vO as the rows see it: the obstacle point's velocity, or zero when the rows
    /// ignore obstacle motion.
    pub fn obstacle_velocity_of(&self, cp: &CriticalPoint) -> Vector3<f64> {
        if self.obstacle_velocity {
            cp.obstacle_velocity
        } else {
            Vector3::zeros()
        }
    }
}
