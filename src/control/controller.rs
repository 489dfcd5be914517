//! The controller interface: sensed snapshot + goal → joint-rate command. The paper's
//! QP controller is one implementation ([`super::QpController`]); a user's own runs in
//! the same loop ([`crate::Runner::with_controller`]) and is judged the same way.

use super::{RateCommand, Sensed};
use crate::trajectory::Goal;

/// Anything that turns what the sensors report into joint-rate targets, once per control
/// period.
///
/// It receives only the [`Sensed`] snapshot (after the world's latency and noise) and the
/// task's goal at the present time — never an engine, nor the judge's truth: a
/// [`Sensed`] holds no contacts or forces, so this does not compile:
///
/// ```compile_fail
/// use clearance::control::{Controller, RateCommand, Sensed};
/// use clearance::Goal;
///
/// struct Peek;
/// impl Controller for Peek {
///     fn command(&mut self, sensed: &Sensed, _: &Goal) -> RateCommand {
///         let touching = sensed.touches.len(); // the truth is not there
///         RateCommand::rates(vec![touching as f64; 7])
///     }
/// }
/// ```
///
/// A controller that holds the arm still:
///
/// ```
/// use clearance::control::{Controller, RateCommand, Sensed};
/// use clearance::{Goal, Runner, World};
///
/// struct Hold;
/// impl Controller for Hold {
///     fn command(&mut self, sensed: &Sensed, _: &Goal) -> RateCommand {
///         RateCommand::rates(vec![0.0; sensed.joint_rates.len()])
///     }
/// }
///
/// let world = World::load_with("worlds/crossing.toml", &["sim.duration=0.2".into()])?;
/// let mut runner = Runner::new(&world).with_controller(Box::new(Hold));
/// while !runner.finished() {
///     runner.step();
/// }
/// assert_eq!(runner.finish().controller, "custom");
/// # Ok::<(), clearance::WorldError>(())
/// ```
pub trait Controller {
    /// The joint-rate command for the next control period [rad/s or m/s per joint].
    fn command(&mut self, sensed: &Sensed, goal: &Goal) -> RateCommand;

    /// The name summary.json gives the controller: "qp" for the built-in one.
    fn name(&self) -> &str {
        "custom"
    }
}

/// A borrowed controller runs as itself (the caller keeps it, to look at after the run).
impl<C: Controller + ?Sized> Controller for &mut C {
    fn command(&mut self, sensed: &Sensed, goal: &Goal) -> RateCommand {
        (**self).command(sensed, goal)
    }

    fn name(&self) -> &str {
        (**self).name()
    }
}
