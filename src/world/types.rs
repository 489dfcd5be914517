//! A validated world: the scenario a run is built from, and what it must show.

use super::StressSpec;
use crate::control::{ControllerSpec, Sensing};
use crate::physics::{Obstacle, SimSpec};
use crate::robot::Robot;
use crate::trajectory::{Orientation, Task};
use std::path::PathBuf;

/// What a run must show.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Expect {
    /// No arm–obstacle contact.
    pub collision_free: Option<bool>,
    /// Largest tracking error [m].
    pub max_tracking_error: Option<f64>,
    /// Smallest clearance over all obstacles [m].
    pub min_clearance: Option<f64>,
    /// Largest tool orientation error [rad] (a task with an orientation).
    pub max_orientation_error: Option<f64>,
    /// No contact between two links of the arm.
    pub self_collision_free: Option<bool>,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct World {
    /// Name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The world file.
    pub file: PathBuf,
    /// The arm.
    pub robot: Robot,
    /// Initial joint positions.
    pub initial_joints: Vec<f64>,
    /// End-effector task.
    pub task: Task,
    /// What the task asks of the tool's orientation.
    pub orientation: Orientation,
    /// Controller settings.
    pub controller: ControllerSpec,
    /// Simulation settings.
    pub sim: SimSpec,
    /// What the controller's sensors add: latency and noise (`[sim]` keys).
    pub sensing: Sensing,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Expectations.
    pub expect: Expect,
    /// The `[stress]` table, if any, for stress runs.
    pub stress: Option<StressSpec>,
    /// The world's TOML text after `--set` overrides (stress scenarios extend it).
    pub source: String,
}
