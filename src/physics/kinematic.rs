//! The ideal kinematic twin: motors that follow their command exactly
//! (θ ← θ + dt·θ̇_cmd), obstacles that follow their motions — a free-flying (dynamic) one
//! ballistically under the world's gravity — and pass through the arm. A touch is a
//! signed distance ≤ 0 on the same parry shapes Rapier uses.

use super::{
    Body, Engine, EngineKind, Obstacle, SceneShapes, SimSpec, SteerError, Truth, measure_arm,
    measure_pairs, obstacle::steer_in, touches_of,
};
use crate::control::Sensed;
use crate::robot::Robot;
use nalgebra::{Isometry3, Point3, Vector3};

/// The kinematic engine's state.
#[derive(Debug, Clone)]
pub struct KinematicEngine {
    robot: Robot,
    shapes: SceneShapes,
    obstacles: Vec<Obstacle>,
    gravity: Vector3<f64>,
    dt: f64,
    q: Vec<f64>,
    rates: Vec<f64>,
    /// Simulated time [s], a running sum of dt as in the Rapier engine.
    time: f64,
}

impl KinematicEngine {
    /// The arm at `q0`, at rest; the obstacles at their starts.
    pub fn new(robot: &Robot, q0: &[f64], obstacles: &[Obstacle], spec: &SimSpec) -> Self {
        KinematicEngine {
            robot: robot.clone(),
            shapes: SceneShapes::new(robot, obstacles).ignoring(&spec.ignored_pairs),
            obstacles: obstacles.to_vec(),
            gravity: spec.gravity,
            dt: spec.dt,
            q: q0.to_vec(),
            rates: vec![0.0; q0.len()],
            time: 0.0,
        }
    }

    /// Position and velocity of obstacle `o` at time `t`: fixed, on its motion, or in
    /// free flight p0 + v0 t + ½ g t² (its orientation never changes).
    fn obstacle_state(&self, o: &Obstacle, t: f64) -> (Point3<f64>, Vector3<f64>) {
        match &o.body {
            Body::Fixed => (o.position, Vector3::zeros()),
            Body::Kinematic(m) => m.at(&o.position, t),
            Body::Dynamic { velocity, .. } => (
                o.position + velocity * t + self.gravity * (0.5 * t * t),
                velocity + self.gravity * t,
            ),
        }
    }
}

impl Engine for KinematicEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Kinematic
    }

    fn shapes(&self) -> &SceneShapes {
        &self.shapes
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn measure(&self, range: f64) -> Truth {
        let link_poses = self.robot.forward(&self.q).links;
        let states: Vec<(Point3<f64>, Vector3<f64>)> = self
            .obstacles
            .iter()
            .map(|o| self.obstacle_state(o, self.time))
            .collect();
        let obstacle_poses: Vec<Isometry3<f64>> = states
            .iter()
            .zip(&self.obstacles)
            .map(|((p, _), o)| o.pose_at(*p))
            .collect();
        // Obstacles translate without turning: every material point has the body's velocity.
        let pairs = measure_pairs(&self.shapes, &link_poses, &obstacle_poses, range, |j, _| {
            states[j].1
        });
        let touches = touches_of(&pairs);
        let (self_pairs, self_touches) = measure_arm(&self.shapes, &link_poses, range);
        Truth {
            exact: Sensed {
                time: self.time,
                joint_positions: self.q.clone(),
                joint_rates: self.rates.clone(),
                link_poses,
                obstacle_poses,
                range,
                pairs,
                self_pairs,
            },
            touches,
            self_touches,
        }
    }

    fn set_joint_rate_targets(&mut self, rates: &[f64]) {
        for (r, &v) in self.rates.iter_mut().zip(rates) {
            *r = if v.is_finite() { v } else { 0.0 };
        }
    }

    fn advance(&mut self) {
        for (q, r) in self.q.iter_mut().zip(&self.rates) {
            *q += self.dt * r;
        }
        self.time += self.dt;
    }

    fn steer_obstacle(
        &mut self,
        index: usize,
        position: Point3<f64>,
        velocity: Vector3<f64>,
    ) -> Result<(), SteerError> {
        steer_in(
            &mut self.obstacles,
            |o| o,
            index,
            self.time,
            position,
            velocity,
        )
        .map(|_| ())
    }
}
