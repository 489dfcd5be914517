//! Simulation settings and the engines by name, with their defaults in one place.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Which engine moves the bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// Rapier: the arm as a multibody with torque-limited velocity motors, obstacles as
    /// fixed, kinematic or dynamic bodies with contacts.
    Rapier,
    /// The ideal kinematic twin: θ ← θ + dt·θ̇_cmd exactly; obstacles follow their
    /// motions (free-flying ones ballistically) and pass through the arm.
    Kinematic,
}

impl EngineKind {
    /// All engines, in CLI order.
    pub const ALL: [EngineKind; 2] = [EngineKind::Rapier, EngineKind::Kinematic];

    /// The world-file / CLI name.
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Rapier => "rapier",
            EngineKind::Kinematic => "kinematic",
        }
    }
}

impl FromStr for EngineKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        EngineKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = EngineKind::ALL.iter().map(|k| k.name()).collect();
                format!(
                    "unknown engine '{s}'; expected one of: {}",
                    names.join(", ")
                )
            })
    }
}

impl fmt::Display for EngineKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSpec {
    /// Which engine.
    pub engine: EngineKind,
    /// Time step [s]: the control period and the engine's step.
    pub dt: f64,
    /// Rapier substeps per step (its `num_solver_iterations`). One substep integrates
    /// the motor's rate over the whole step, as the kinematic controller assumes.
    pub substeps: usize,
    /// Gravity [m/s²].
    pub gravity: Vector3<f64>,
    /// Simulated time [s].
    pub duration: f64,
}

impl SimSpec {
    /// The defaults for a run of `duration` seconds: Rapier, dt 1 ms, one substep,
    /// gravity 9.81 m/s² along −z.
    pub fn for_duration(duration: f64) -> Self {
        SimSpec {
            engine: EngineKind::Rapier,
            dt: 1e-3,
            substeps: 1,
            gravity: Vector3::new(0.0, 0.0, -9.81),
            duration,
        }
    }
}
