//! A world built in code, without a world file: the same defaults as an empty table,
//! and the same start checks as the loader (joints within limits, nothing inside the arm).

use super::tables::MAX_STEPS;
use super::{Expect, Judge, World, WorldError, start};
use crate::control::{ControllerSpec, Sensing};
use crate::physics::{Obstacle, SimSpec, convexify_meshes};
use crate::robot::Robot;
use crate::trajectory::{Orientation, Task};
use std::path::PathBuf;

impl World {
    /// A world of `robot` starting at `initial_joints` [rad or m] and moving its tool along
    /// `task`, with every default of a world file that gives only `[robot]` and `[task]`
    /// (controller as [`ControllerSpec::for_robot`], [`SimSpec::for_duration`] of the task,
    /// exact sensing, no obstacle, nothing expected). Change the public fields to taste;
    /// add obstacles with [`World::with_obstacle`], which checks them.
    ///
    /// ```
    /// use clearance::{Point3, Robot, Task, World};
    ///
    /// let robot = Robot::from_urdf_file("urdf/pa10.urdf", None, Some("tool"))?;
    /// let q0 = [0.0, -0.785, 0.0, 1.571, 0.0, -0.785, 0.0];
    /// let task = Task::Line { to: Point3::new(0.1, 0.1, 1.0), duration: 1.0 };
    /// let world = World::new("line", robot, &q0, task)?;
    /// assert_eq!(world.sim.duration, 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        name: &str,
        mut robot: Robot,
        initial_joints: &[f64],
        task: Task,
    ) -> Result<World, WorldError> {
        let fail = |message: String| WorldError::at(&in_code(name), "", None, message);
        if let Some(why) = start::world_name_problem(name)
            .or_else(|| start::joints_problem(&robot, initial_joints))
        {
            return Err(fail(why));
        }
        let duration = task.duration();
        let steps = duration / SimSpec::for_duration(duration).dt;
        if !(duration.is_finite() && duration > 0.0 && steps.round() <= MAX_STEPS as f64) {
            return Err(fail(format!(
                "the task lasts {duration} s; expected more than 0 s and at most {MAX_STEPS} steps at the default dt"
            )));
        }
        convexify_meshes(&mut robot, false);
        if let Some(why) = start::self_touch_problem(&robot, &robot.forward(initial_joints)) {
            return Err(fail(why));
        }
        Ok(World {
            name: name.to_string(),
            description: String::new(),
            file: in_code(name),
            controller: ControllerSpec::for_robot(&robot),
            sim: SimSpec::for_duration(task.duration()),
            robot,
            initial_joints: initial_joints.to_vec(),
            task,
            orientation: Orientation::Free,
            sensing: Sensing::default(),
            obstacles: Vec::new(),
            environment: Vec::new(),
            ignore: Vec::new(),
            expect: Expect::default(),
            judge: Judge::default(),
            stress: None,
            source: String::new(),
        })
    }

    /// The world with `obstacle` added; refused when its name is not a plain name or is
    /// taken, its position, sizes, mass or velocity are not finite (at most 1e6 in
    /// magnitude) and positive where they must be (the world file's rules,
    /// `start::obstacle_values_problem`), or it starts inside the arm. (A motion's numbers
    /// are not checked here: a non-finite one stops the run as diverged.)
    pub fn with_obstacle(mut self, obstacle: Obstacle) -> Result<World, WorldError> {
        let fail = |message: String| WorldError::at(&self.file, "", None, message);
        if let Some(why) = start::obstacle_name_problem(&obstacle.name) {
            return Err(fail(why));
        }
        if let Some((_, why)) = start::obstacle_values_problem(&obstacle) {
            return Err(fail(format!("obstacle '{}': {why}", obstacle.name)));
        }
        if let Some(why) = start::obstacle_name_taken(&self.bodies(), &obstacle.name) {
            return Err(fail(why));
        }
        let frames = self.robot.forward(&self.initial_joints);
        if let Some(why) = start::obstacle_inside_problem(&self.robot, &frames, &obstacle) {
            return Err(fail(why));
        }
        self.obstacles.push(obstacle);
        Ok(self)
    }

    /// The world with the fixed environment body `body` added (a table, a floor: see
    /// [`World::environment`]); refused as [`World::with_obstacle`] refuses an obstacle,
    /// and when its body is not [`Body::Fixed`](crate::physics::Body::Fixed). A link
    /// that rests on it must be in [`World::ignore`] before it is added.
    pub fn with_environment(mut self, body: Obstacle) -> Result<World, WorldError> {
        let fail = |message: String| WorldError::at(&self.file, "", None, message);
        if let Some(why) = start::obstacle_name_problem(&body.name) {
            return Err(fail(why.replace("obstacle name", "environment name")));
        }
        if body.body != crate::physics::Body::Fixed {
            return Err(fail(format!(
                "environment body '{}' must be fixed (a moving body is an obstacle)",
                body.name
            )));
        }
        if let Some((_, why)) = start::obstacle_values_problem(&body) {
            return Err(fail(format!("environment body '{}': {why}", body.name)));
        }
        if let Some(why) = start::obstacle_name_taken(&self.bodies(), &body.name) {
            return Err(fail(why));
        }
        let frames = self.robot.forward(&self.initial_joints);
        let skip = |li: usize| {
            self.ignore
                .iter()
                .any(|(l, b)| *b == body.name && self.robot.link_index(l) == Some(li))
        };
        if let Some(why) = start::obstacle_inside_problem_but(&self.robot, &frames, &body, &skip) {
            return Err(fail(why));
        }
        self.environment.push(body);
        Ok(self)
    }
}

/// What errors name as the file of a world built in code.
fn in_code(name: &str) -> PathBuf {
    PathBuf::from(format!("world '{name}' (built in code)"))
}
