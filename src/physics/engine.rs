//! The engine interface: what the control loop needs from whatever moves the bodies.

use super::Truth;
use super::{
    KinematicEngine, Obstacle, RapierEngine, SceneShapes, SimSpec, SteerError, spec::EngineKind,
};
use crate::robot::Robot;
use nalgebra::{Point3, Vector3};

/// Something that moves the arm and the obstacles by dt and reports what it sees.
pub trait Engine {
    /// Which engine this is.
    fn kind(&self) -> EngineKind;
    /// The shapes it measures on.
    fn shapes(&self) -> &SceneShapes;
    /// Simulated time \[s\].
    fn time(&self) -> f64;
    /// A snapshot of the current state; every link–obstacle pair closer than `range`
    /// \[m\] is measured, exactly ([`super::measure_pairs`]); per-obstacle clearance:
    /// [`super::clearances`].
    fn measure(&self, range: f64) -> Truth;
    /// Sets the joint-rate targets for the next step (rad/s or m/s); non-finite values
    /// become 0.
    fn set_joint_rate_targets(&mut self, rates: &[f64]);
    /// Advances by one time step dt.
    fn advance(&mut self);
    /// From the present time on, kinematic obstacle `index` moves at constant `velocity`
    /// [m/s] from `position` \[m\] ([`Obstacle::steer`]): placed there now, seen there
    /// by the next measurement, and carried on by the steps after. Refused for a fixed or
    /// dynamic body.
    fn steer_obstacle(
        &mut self,
        index: usize,
        position: Point3<f64>,
        velocity: Vector3<f64>,
    ) -> Result<(), SteerError>;
}

/// The engine `spec` names, with the arm at `q0` and the obstacles at their starts.
pub fn build_engine(
    robot: &Robot,
    q0: &[f64],
    obstacles: &[Obstacle],
    spec: &SimSpec,
) -> Box<dyn Engine> {
    match spec.engine {
        EngineKind::Rapier => Box::new(RapierEngine::new(robot, q0, obstacles, spec)),
        EngineKind::Kinematic => Box::new(KinematicEngine::new(robot, q0, obstacles, spec)),
        #[cfg(feature = "mujoco")]
        EngineKind::Mujoco => Box::new(super::MujocoEngine::new(robot, q0, obstacles, spec)),
        // Worlds from files, the command line and the Python package refuse the word
        // first (EngineKind::parse_available); a world built in code reaches this.
        #[cfg(not(feature = "mujoco"))]
        EngineKind::Mujoco => panic!(
            "engine mujoco: this build has no MuJoCo engine (build with the cargo feature `mujoco`)"
        ),
    }
}
