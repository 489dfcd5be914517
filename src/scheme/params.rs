//! The constants of the obstacle rows and the gate that decides which points get rows.

use super::{CriticalPoint, Scheme};
use nalgebra::Vector3;

named_enum! {
    /// How eq. (5)'s row switches on when a point enters the safety margin.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Activation("activation") {
        /// As the paper writes eq. (5): the constant c, at full strength from the first
        /// step inside the margin (the commanded rates jump).
        Step = "step",
        /// c replaced by −ρ ξ (d − d_s)/(d_m − d_s), continuous in the clearance d: slack
        /// (an approach at up to ξ allowed) at the margin d_m, no approach at d_s, a push
        /// away below it.
        Smooth = "smooth",
    }
}

/// Constants of the obstacle rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchemeParams {
    /// c of eq. (5) [m²/s]: |OC| d|OC|/dt ≥ c while a point is active (step activation).
    pub c: f64,
    /// Escape speed of eq. (2) at zero clearance [m/s]; it falls linearly to 0 at the margin.
    pub escape_speed: f64,
    /// Safety margin \[m\]: surface clearance below which eq. (5), (6) and (2) act.
    pub safety_margin: f64,
    /// Feed each obstacle's velocity vO into its rows.
    pub obstacle_velocity: bool,
    /// How eq. (5)'s row switches on.
    pub activation: Activation,
    /// ξ of the damper and of smooth activation [m/s]: the approach speed allowed at the
    /// activation distance.
    pub damper_gain: f64,
    /// d_s \[m\]: clearance at which no approach is allowed; `None`: a fifth of the
    /// activation distance.
    pub stop_distance: Option<f64>,
    /// d_i of the damper \[m\]: clearance below which its row acts; `None`: the safety margin.
    pub influence_distance: Option<f64>,
    /// The control period the rows are held for \[s\] (the controller sets its dt): the
    /// damper's rate constant ξ/(d_a − d_s) is capped at 1/period, the discrete-time form
    /// ([`SchemeParams::damper_rate`]). `None`: no cap (continuous time).
    pub period: Option<f64>,
}

impl Default for SchemeParams {
    fn default() -> Self {
        SchemeParams {
            c: 5e-4,
            escape_speed: 0.05,
            safety_margin: 0.04,
            obstacle_velocity: true,
            activation: Activation::Smooth,
            damper_gain: 0.5,
            stop_distance: None,
            influence_distance: None,
            period: None,
        }
    }
}

impl SchemeParams {
    /// The clearance below which `scheme`'s rows act \[m\]: the damper's influence
    /// distance, the safety margin for the others. Every scheme is named, so a new one
    /// says its range here, and [`SchemeParams::measuring_range`] follows.
    pub fn activation_distance(&self, scheme: Scheme) -> f64 {
        match scheme {
            Scheme::Damper => self.influence_distance.unwrap_or(self.safety_margin),
            Scheme::Inequality | Scheme::Sign | Scheme::Equality | Scheme::None => {
                self.safety_margin
            }
        }
    }

    /// d_s for `scheme` \[m\] (see [`SchemeParams::stop_distance`]).
    pub fn stop_distance_for(&self, scheme: Scheme) -> f64 {
        self.stop_distance
            .unwrap_or(0.2 * self.activation_distance(scheme))
    }

    /// Whether a critical point at signed clearance `distance` \[m\] gets `scheme`'s rows.
    /// The one place the activation distance gates the rows.
    pub fn is_active(&self, scheme: Scheme, distance: f64) -> bool {
        distance < self.activation_distance(scheme)
    }

    /// The clearance within which distances must be measured exactly \[m\]: the safety
    /// margin (the judge's margin events) or the farthest activation distance of any
    /// scheme, whichever is larger.
    pub fn measuring_range(&self) -> f64 {
        Scheme::ALL
            .into_iter()
            .map(|s| self.activation_distance(s))
            .fold(self.safety_margin, f64::max)
    }

    /// −k (d − d_s), k = ξ/(d_a − d_s): the least rate of change of the clearance [m/s]
    /// the damper form allows at clearance `d`, with d_a `scheme`'s activation distance.
    ///
    /// In discrete time, with the rate held for a period h, the clearance the row lets
    /// through one step is d' ≈ d − h·k(d − d_s), i.e. d' − d_s ≈ (1 − kh)(d − d_s):
    /// below d_s for kh > 1 (at `safety_margin` 0.02 and dt 0.05 s, kh = 1.56). So k is
    /// capped at 1/h ([`SchemeParams::period`]): the row's promise, no closing below d_s
    /// once active, then holds (to first order in h) for any ξ and h; at kh = 1 a point
    /// may reach d_s in one step, never pass it.
    pub fn damper_rate(&self, scheme: Scheme, d: f64) -> f64 {
        let (da, ds) = (
            self.activation_distance(scheme),
            self.stop_distance_for(scheme),
        );
        let mut k = self.damper_gain / (da - ds);
        if let Some(h) = self.period
            && h > 0.0
        {
            k = k.min(1.0 / h);
        }
        -k * (d - ds)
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
