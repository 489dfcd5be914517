//! MuJoCo (feature `mujoco`, through mujoco-rs and the MuJoCo 3.17 C library): the arm as
//! nested bodies on hinge and slide joints with effort-limited velocity servos, the
//! obstacles as mocap bodies (fixed, kinematic) or free bodies (dynamic), all from the
//! same shapes the judge measures on ([`super::mjcf`]). It reports the bodies' poses,
//! joint states and the contacts that carried force; distances come from the shared
//! [`SceneShapes`], as for the other engines.

use super::mjcf::{joint_name, link_body, link_geom, mjcf, obstacle_body, obstacle_geom};
use super::{
    Body, Engine, EngineKind, Obstacle, SceneShapes, SimSpec, SteerError, Touch, Truth,
    measure_arm, measure_pairs, touches_of,
};
use crate::control::Sensed;
use crate::robot::Robot;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::sync::Arc;

/// What a MuJoCo geom belongs to.
#[derive(Debug, Clone, Copy)]
enum Owner {
    /// Link, and the shape's index among its collision shapes.
    Link(usize, usize),
    Obstacle(usize),
}

/// One obstacle's body in the model.
#[derive(Debug, Clone)]
struct ObstacleBody {
    spec: Obstacle,
    body: usize,
    /// Its mocap index (fixed and kinematic bodies).
    mocap: Option<usize>,
    /// qvel address of its free joint (dynamic bodies).
    dof: Option<usize>,
}

/// A running MuJoCo model and its data.
pub struct MujocoEngine {
    data: MjData<Arc<MjModel>>,
    shapes: SceneShapes,
    /// Body id of each chain link.
    links: Vec<usize>,
    /// qpos and qvel address of each movable joint (joint-vector order).
    joints: Vec<(usize, usize)>,
    obstacles: Vec<ObstacleBody>,
    owners: HashMap<usize, Owner>,
    /// Contacts of the last step that carried force: (link, shape, obstacle, force [N]).
    forces: Vec<(usize, usize, usize, f64)>,
    /// The motors' rate targets [rad/s or m/s] and torque limits (URDF efforts).
    targets: Vec<f64>,
    efforts: Vec<f64>,
    /// Scratch for MuJoCo's nv × nv mass matrix.
    mass: Vec<f64>,
    dt: f64,
    time: f64,
}

impl std::fmt::Debug for MujocoEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MujocoEngine")
            .field("links", &self.links.len())
            .field("obstacles", &self.obstacles.len())
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

fn pose_of(p: &[f64; 3], q: &[f64; 4]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}

fn id(model: &MjModel, kind: MjtObjBase, name: &str) -> usize {
    model
        .name_to_id(kind, name)
        .unwrap_or_else(|| panic!("the generated MJCF names {name}"))
}

impl MujocoEngine {
    /// Builds the arm at joint positions `q0` (at rest) and the obstacles at their
    /// starts. Panics only if MuJoCo refuses the MJCF this module generated.
    pub fn new(robot: &Robot, q0: &[f64], obstacles: &[Obstacle], spec: &SimSpec) -> Self {
        let shapes = SceneShapes::new(robot, obstacles).ignoring(&spec.ignored_pairs);
        let xml = mjcf(robot, obstacles, &shapes, spec);
        let model = Arc::new(
            MjModel::from_xml_string(&xml)
                .unwrap_or_else(|e| panic!("MuJoCo refused the generated model: {e}")),
        );
        let m = &*model;
        let links: Vec<usize> = (0..robot.links.len())
            .map(|i| id(m, MjtObjBase::mjOBJ_BODY, &link_body(i)))
            .collect();
        let joints: Vec<(usize, usize)> = (0..robot.dof())
            .map(|k| {
                let j = id(m, MjtObjBase::mjOBJ_JOINT, &joint_name(k));
                (m.jnt_qposadr()[j] as usize, m.jnt_dofadr()[j] as usize)
            })
            .collect();
        let mut owners = HashMap::new();
        for (i, s) in shapes.links.iter().enumerate() {
            for si in 0..s.len() {
                owners.insert(
                    id(m, MjtObjBase::mjOBJ_GEOM, &link_geom(i, si)),
                    Owner::Link(i, si),
                );
            }
        }
        let mut bodies = Vec::new();
        for (j, o) in obstacles.iter().enumerate() {
            owners.insert(
                id(m, MjtObjBase::mjOBJ_GEOM, &obstacle_geom(j)),
                Owner::Obstacle(j),
            );
            let body = id(m, MjtObjBase::mjOBJ_BODY, &obstacle_body(j));
            let mocap = usize::try_from(m.body_mocapid()[body]).ok();
            let dof = match o.body {
                Body::Dynamic { .. } => {
                    let jt = id(m, MjtObjBase::mjOBJ_JOINT, &obstacle_body(j));
                    Some(m.jnt_dofadr()[jt] as usize)
                }
                _ => None,
            };
            bodies.push(ObstacleBody {
                spec: o.clone(),
                body,
                mocap,
                dof,
            });
        }
        let mut data = MjData::new(model.clone());
        for (k, &(qa, _)) in joints.iter().enumerate() {
            data.qpos_mut()[qa] = q0[k];
        }
        for o in &bodies {
            if let (Body::Dynamic { velocity, .. }, Some(d)) = (&o.spec.body, o.dof) {
                data.qvel_mut()[d..d + 3].copy_from_slice(velocity.as_slice());
            }
        }
        data.forward();
        MujocoEngine {
            data,
            shapes,
            links,
            joints,
            obstacles: bodies,
            owners,
            forces: Vec::new(),
            targets: vec![0.0; robot.dof()],
            efforts: robot.limits().iter().map(|l| l.effort).collect(),
            mass: vec![0.0; (model.ffi().nv as usize).pow(2)],
            dt: spec.dt,
            time: 0.0,
        }
    }

    fn body_pose(&self, body: usize) -> Isometry3<f64> {
        pose_of(&self.data.xpos()[body], &self.data.xquat()[body])
    }

    /// Velocity of obstacle `j`'s material point at world point `p` [m/s].
    fn obstacle_velocity_at(&self, j: usize, p: &Point3<f64>) -> Vector3<f64> {
        let o = &self.obstacles[j];
        match (&o.spec.body, o.dof) {
            (Body::Kinematic(m), _) => m.at(&o.spec.position, self.time).1,
            (Body::Dynamic { .. }, Some(d)) => {
                // A free joint's qvel: the body origin's linear velocity (world), then
                // the angular velocity in the body frame.
                let v = &self.data.qvel()[d..d + 6];
                let pose = self.body_pose(o.body);
                let w = pose.rotation * Vector3::new(v[3], v[4], v[5]);
                Vector3::new(v[0], v[1], v[2])
                    + w.cross(&(p - Point3::from(pose.translation.vector)))
            }
            _ => Vector3::zeros(),
        }
    }

    /// The link–obstacle contacts of the step just taken that carried force.
    fn contact_forces(&self) -> Vec<(usize, usize, usize, f64)> {
        let mut out: Vec<(usize, usize, usize, f64)> = Vec::new();
        for (c, contact) in self.data.contact().iter().enumerate() {
            let owners = (
                self.owners.get(&(contact.geom1 as usize)),
                self.owners.get(&(contact.geom2 as usize)),
            );
            let (link, shape, obstacle) = match owners {
                (Some(Owner::Link(l, s)), Some(Owner::Obstacle(o)))
                | (Some(Owner::Obstacle(o)), Some(Owner::Link(l, s))) => (*l, *s, *o),
                _ => continue,
            };
            if self.shapes.is_ignored(link, obstacle) {
                continue;
            }
            let normal = self.data.contact_force(c)[0];
            if normal > 0.0 {
                match out
                    .iter_mut()
                    .find(|f| (f.0, f.1, f.2) == (link, shape, obstacle))
                {
                    Some(f) => f.3 += normal,
                    None => out.push((link, shape, obstacle, normal)),
                }
            }
        }
        out
    }

    /// Puts the fixed and kinematic obstacles at their poses at time `t`.
    fn place_mocaps(&mut self, t: f64) {
        for o in &self.obstacles {
            let Some(k) = o.mocap else { continue };
            let p = match &o.spec.body {
                Body::Kinematic(m) => m.at(&o.spec.position, t).0,
                _ => o.spec.position,
            };
            let pose = o.spec.pose_at(p);
            let q = pose.rotation.quaternion();
            self.data.mocap_pos_mut()[k] = [p.x, p.y, p.z];
            self.data.mocap_quat_mut()[k] = [q.w, q.i, q.j, q.k];
        }
    }
}

impl Engine for MujocoEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Mujoco
    }

    fn shapes(&self) -> &SceneShapes {
        &self.shapes
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn measure(&self, range: f64) -> Truth {
        let link_poses: Vec<Isometry3<f64>> =
            self.links.iter().map(|&b| self.body_pose(b)).collect();
        let obstacle_poses: Vec<Isometry3<f64>> = self
            .obstacles
            .iter()
            .map(|o| self.body_pose(o.body))
            .collect();
        let pairs = measure_pairs(&self.shapes, &link_poses, &obstacle_poses, range, |j, p| {
            self.obstacle_velocity_at(j, p)
        });
        // A touch: signed distance ≤ 0, or a contact that carried force in the last step.
        let mut touches: Vec<Touch> = touches_of(&pairs);
        for &(link, shape, obstacle, force) in &self.forces {
            match touches
                .iter_mut()
                .find(|c| c.link == link && c.shape == shape && c.obstacle == obstacle)
            {
                Some(c) => c.force = force,
                None => touches.push(Touch {
                    link,
                    shape,
                    obstacle,
                    depth: 0.0,
                    force,
                }),
            }
        }
        let (self_pairs, self_touches) = measure_arm(&self.shapes, &link_poses, range);
        let (q, v) = (self.data.qpos(), self.data.qvel());
        Truth {
            exact: Sensed {
                time: self.time,
                joint_positions: self.joints.iter().map(|&(a, _)| q[a]).collect(),
                joint_rates: self.joints.iter().map(|&(_, d)| v[d]).collect(),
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
        for (c, &v) in self.targets.iter_mut().zip(rates) {
            *c = if v.is_finite() { v } else { 0.0 };
        }
    }

    /// One MuJoCo step with the mocap obstacles already at their poses at t + dt (as
    /// Rapier's kinematic bodies are driven to theirs). The motors are velocity servos
    /// on MuJoCo's own model: after mj_step1 (mass matrix M and bias forces c at the
    /// present state), τ = M (θ̇_cmd − θ̇)/dt + c, clamped at the URDF efforts, reaches
    /// the commanded rates in one step when the efforts allow and nothing pushes (a
    /// contact does, unforeseen by the servo: the arm yields to it); mj_step2 applies τ
    /// with the contacts and integrates. Then the bodies' poses are brought to the new
    /// joint positions (the step leaves them at its start).
    fn advance(&mut self) {
        let t_next = self.time + self.dt;
        self.place_mocaps(t_next);
        self.data.step1();
        let nv = self.data.model().ffi().nv as usize;
        self.data
            .full_m(&mut self.mass)
            .expect("the scratch holds nv × nv");
        let (v, bias) = (self.data.qvel(), self.data.qfrc_bias());
        let torques: Vec<f64> = self
            .joints
            .iter()
            .enumerate()
            .map(|(k, &(_, a))| {
                let inertial: f64 = self
                    .joints
                    .iter()
                    .enumerate()
                    .map(|(l, &(_, b))| self.mass[a * nv + b] * (self.targets[l] - v[b]))
                    .sum();
                let e = self.efforts[k];
                (inertial / self.dt + bias[a]).clamp(-e, e)
            })
            .collect();
        self.data.ctrl_mut().copy_from_slice(&torques);
        self.data.step2();
        self.forces = self.contact_forces();
        self.data.kinematics();
        self.time = t_next;
    }

    fn steer_obstacle(
        &mut self,
        index: usize,
        position: Point3<f64>,
        velocity: Vector3<f64>,
    ) -> Result<(), SteerError> {
        super::obstacle::steer_in(
            &mut self.obstacles,
            |o| &mut o.spec,
            index,
            self.time,
            position,
            velocity,
        )?;
        self.place_mocaps(self.time);
        self.data.kinematics();
        Ok(())
    }
}
