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
    /// Largest tracking error \[m\].
    pub max_tracking_error: Option<f64>,
    /// Smallest clearance over all obstacles \[m\].
    pub min_clearance: Option<f64>,
    /// Smallest clearance over the environment bodies \[m\].
    pub min_environment_clearance: Option<f64>,
    /// Largest tool orientation error \[rad\] (a task with an orientation).
    pub max_orientation_error: Option<f64>,
    /// No contact between two links of the arm.
    pub self_collision_free: Option<bool>,
    /// The task kept within its tolerance at every step.
    pub task_kept: Option<bool>,
}

/// The task tolerance's default \[m\]: a run whose tool stays within 10 mm of its goal
/// kept its task.
pub const DEFAULT_TASK_TOLERANCE: f64 = 0.01;

/// The orientation tolerance's default \[rad\] (about 2.9°).
pub const DEFAULT_ORIENTATION_TOLERANCE: f64 = 0.05;

/// How a run is judged beyond contact: when the task counts as kept (`[task] tolerance`,
/// `[task] orientation_tolerance`) and when the run counts as engaged (`[judge]
/// engaged_distance`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judge {
    /// Largest tool position error that keeps the task \[m\].
    pub tolerance: f64,
    /// Largest tool orientation error that keeps the task \[rad\] (tasks with an
    /// orientation only).
    pub orientation_tolerance: f64,
    /// A run is engaged (tested) once a guarded pair — a link and an obstacle, or two
    /// links when self-collision is guarded — comes closer than this \[m\]; `None`: the
    /// controller's safety margin.
    pub engaged_distance: Option<f64>,
}

impl Default for Judge {
    fn default() -> Self {
        Judge {
            tolerance: DEFAULT_TASK_TOLERANCE,
            orientation_tolerance: DEFAULT_ORIENTATION_TOLERANCE,
            engaged_distance: None,
        }
    }
}

impl Judge {
    /// The engaged distance for a controller with safety margin `margin` \[m\].
    pub fn engaged_within(&self, margin: f64) -> f64 {
        self.engaged_distance.unwrap_or(margin)
    }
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
    /// The fixed environment (`[[environment]]`: a table, a floor, a wall): collided
    /// with and avoided as obstacles are, its clearance reported apart from theirs.
    pub environment: Vec<Obstacle>,
    /// (link, body) name pairs left out of the judging and the avoidance rows (`[judge]
    /// ignore`); the body an obstacle or an environment body.
    pub ignore: Vec<(String, String)>,
    /// Expectations.
    pub expect: Expect,
    /// How the run is judged beyond contact: task tolerance, engagement.
    pub judge: Judge,
    /// The `[stress]` table, if any, for stress runs.
    pub stress: Option<StressSpec>,
    /// The world's TOML text after `--set` overrides (stress scenarios extend it).
    pub source: String,
}

impl World {
    /// Every body the engine moves or holds, in the order of its indices: the obstacles,
    /// then the environment bodies.
    pub fn bodies(&self) -> Vec<Obstacle> {
        self.obstacles
            .iter()
            .chain(&self.environment)
            .cloned()
            .collect()
    }

    /// The name of body `j` of [`World::bodies`].
    pub fn body_name(&self, j: usize) -> &str {
        match j.checked_sub(self.obstacles.len()) {
            None => &self.obstacles[j].name,
            Some(k) => &self.environment[k].name,
        }
    }

    /// Whether body `j` of [`World::bodies`] is an environment body.
    pub fn is_environment(&self, j: usize) -> bool {
        j >= self.obstacles.len()
    }

    /// The `ignore` pairs as (link, body) indices of the chain and of [`World::bodies`];
    /// a pair whose body is not in the world (an obstacle a stress run replaced) is
    /// dropped.
    pub fn ignored_pairs(&self) -> Vec<(usize, usize)> {
        let bodies = self.bodies();
        self.ignore
            .iter()
            .filter_map(|(l, b)| {
                Some((
                    self.robot.link_index(l)?,
                    bodies.iter().position(|o| &o.name == b)?,
                ))
            })
            .collect()
    }

    /// The world's engine (`[sim] engine`) over [`World::bodies`], with the `ignore`
    /// pairs left out of its measurements.
    pub fn engine(&self) -> Box<dyn crate::physics::Engine> {
        let mut spec = self.sim.clone();
        spec.ignored_pairs = self.ignored_pairs();
        crate::physics::build_engine(&self.robot, &self.initial_joints, &self.bodies(), &spec)
    }
}
