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
        /// MuJoCo 3.17: the arm on hinge and slide joints with force-limited velocity
        /// actuators, obstacles as mocap or free bodies with MuJoCo's soft contacts; in
        /// builds with the cargo feature `mujoco` only ([`EngineKind::available`]).
        Mujoco = "mujoco",
    }
}

impl EngineKind {
    /// Whether this build has the engine: MuJoCo needs the cargo feature `mujoco`.
    pub fn available(self) -> bool {
        match self {
            EngineKind::Mujoco => cfg!(feature = "mujoco"),
            EngineKind::Rapier | EngineKind::Kinematic => true,
        }
    }

    /// The engines this build has, in [`EngineKind::ALL`] order.
    pub fn built() -> Vec<EngineKind> {
        EngineKind::ALL
            .into_iter()
            .filter(|e| e.available())
            .collect()
    }

    /// The engine named `word`, refused with a message saying how to get it when this
    /// build does not have it.
    pub fn parse_available(word: &str) -> Result<EngineKind, String> {
        let e: EngineKind = word.parse()?;
        if !e.available() {
            return Err(format!(
                "engine {word}: this build has no MuJoCo engine; expected {} (or build with the cargo feature `mujoco`: eval \"$(scripts/mujoco-setup.sh)\"; cargo build --release --features mujoco)",
                EngineKind::built()
                    .iter()
                    .map(|k| k.name())
                    .collect::<Vec<_>>()
                    .join(" or ")
            ));
        }
        Ok(e)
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
