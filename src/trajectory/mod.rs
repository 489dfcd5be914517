//! Paths in time: the end-effector task rd(t) and the prescribed motions of kinematic
//! obstacles, both as position and velocity at t.

mod motion;
mod task;
mod waypoints;

pub use motion::Motion;
pub use task::Task;
