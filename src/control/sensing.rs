//! What the controller's sensors make of the truth: a delay of whole control steps and
//! Gaussian noise on the measured distances, points and obstacle velocities. The judge
//! always sees the truth.

use super::Sensed;
use nalgebra::Vector3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Sensing imperfections, all zero by default (the controller sees the present exactly).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensing {
    /// The controller sees the measurement from this many steps ago.
    pub latency_steps: usize,
    /// σ of the Gaussian added to each measured distance and to each coordinate of its
    /// two closest points \[m\].
    pub distance_noise: f64,
    /// σ of the Gaussian added to each coordinate of a measured obstacle velocity [m/s].
    pub velocity_noise: f64,
    /// Seed of the noise (a stress run uses its own seed), so a run is reproducible.
    pub seed: u64,
}

/// One standard normal draw (Box–Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn normal3(rng: &mut ChaCha8Rng, sigma: f64) -> Vector3<f64> {
    Vector3::new(normal(rng), normal(rng), normal(rng)) * sigma
}

impl Sensing {
    /// True when the controller sees the truth at once (no delay, no noise).
    pub fn is_exact(&self) -> bool {
        self.latency_steps == 0 && self.distance_noise == 0.0 && self.velocity_noise == 0.0
    }

    /// The measurement as the sensors report it: `m` with noise from `rng` on every
    /// link–obstacle and link–link distance, their closest points, and obstacle
    /// velocities. Joint positions and rates (encoders) are exact.
    pub fn corrupt(&self, m: &Sensed, rng: &mut ChaCha8Rng) -> Sensed {
        let mut out = m.clone();
        if self.distance_noise > 0.0 {
            let s = self.distance_noise;
            for p in &mut out.pairs {
                p.proximity.distance += s * normal(rng);
                p.proximity.point1 += normal3(rng, s);
                p.proximity.point2 += normal3(rng, s);
            }
            for p in &mut out.self_pairs {
                p.proximity.distance += s * normal(rng);
                p.proximity.point1 += normal3(rng, s);
                p.proximity.point2 += normal3(rng, s);
            }
        }
        if self.velocity_noise > 0.0 {
            for p in &mut out.pairs {
                p.obstacle_velocity += normal3(rng, self.velocity_noise);
            }
        }
        out
    }
}
