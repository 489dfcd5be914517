//! Simulation settings and the engines by name, with their defaults in one place.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

named_enum! {
    /// Which engine moves the bodies.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    pub enum EngineKind("engine") {
        /// Rapier: the arm as a multibody with torque-limited velocity motors, obstacles
        /// as fixed, kinematic or dynamic bodies with contacts (the world-file default).
        #[default]
        Rapier = "rapier",
        /// The ideal kinematic twin: θ ← θ + dt·θ̇_cmd exactly; obstacles follow their
        /// motions (free-flying ones ballistically) and pass through the arm.
        Kinematic = "kinematic",
    }
}

/// Simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSpec {
    /// Which engine.
    pub engine: EngineKind,
    /// Time step \[s\]: the control period and the engine's step.
    pub dt: f64,
    /// Rapier substeps per step (its `num_solver_iterations`). One substep integrates
    /// the motor's rate over the whole step, as the kinematic controller assumes.
    pub substeps: usize,
    /// Gravity [m/s²].
    pub gravity: Vector3<f64>,
    /// Simulated time \[s\].
    pub duration: f64,
    /// (link, obstacle) index pairs the engine leaves out of its measurements (`[judge]
    /// ignore`, resolved by [`crate::World::engine`]); they still collide.
    pub ignored_pairs: Vec<(usize, usize)>,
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
            ignored_pairs: Vec::new(),
        }
    }
}
