//! Paths in time: the end-effector task rd(t) with its optional orientation R_d(t), and
//! the prescribed motions of kinematic obstacles, both as pose and velocity at t.

mod goal;
mod motion;
mod orientation;
mod task;
mod waypoints;

pub use goal::Goal;
pub use motion::Motion;
pub use orientation::{Orientation, rotation_error};
pub use task::Task;
