//! Rapier: the arm as a multibody with torque-limited velocity motors on a fixed base,
//! obstacles as fixed, kinematic or dynamic bodies. It reports poses, joint states,
//! signed distances and the contacts that carried force, all from the simulated bodies.

use super::convert::{from_pose, from_vec, to_pose, to_vec};
use super::{
    Body, Engine, EngineKind, Obstacle, SceneShapes, SimSpec, SteerError, Touch, Truth,
    measure_arm, measure_pairs, touches_of,
};
use crate::control::Sensed;
use crate::robot::{JointKind, Robot};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use std::collections::HashMap;

/// Motor damping factor: stiff velocity tracking (factors ≤ 1e4 were measured soft:
/// rate errors ≥ 6e-3 rad/s and a sagging arm).
const MOTOR_FACTOR: f64 = 1e6;
/// Distance within which Rapier builds (speculative) contacts [m; length unit 1 m].
/// Rapier's default, 2 cm, let its solver push a link away from a kinematic cube across
/// a 10 mm gap (1089 N in the two-cube world); at 2 mm every force-carrying contact is a
/// touch within 2 mm.
const PREDICTION_DISTANCE: f64 = 0.002;

struct ObstacleBody {
    handle: RigidBodyHandle,
    spec: Obstacle,
}

/// A running Rapier world.
pub struct RapierEngine {
    world: PhysicsWorld,
    /// Body of each chain link: its own, or the body of the link it is fixed to.
    links: Vec<RigidBodyHandle>,
    /// Each link's pose in its body's frame (identity for a link with its own body).
    offsets: Vec<Isometry3<f64>>,
    /// Multibody handle of each movable joint (joint-vector order), and its axis.
    motors: Vec<(MultibodyJointHandle, JointAxis)>,
    shapes: SceneShapes,
    obstacles: Vec<ObstacleBody>,
    owners: HashMap<ColliderHandle, Owner>,
    time: f64,
}

impl std::fmt::Debug for RapierEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierEngine")
            .field("links", &self.links.len())
            .field("obstacles", &self.obstacles.len())
            .field("time", &self.time)
            .finish_non_exhaustive()
    }
}

/// What a collider belongs to.
#[derive(Debug, Clone, Copy)]
enum Owner {
    /// Link, and the shape's index among its collision shapes.
    Link(usize, usize),
    Obstacle(usize),
}

/// A link–obstacle contact through which Rapier's solver pushed in the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ContactForce {
    link: usize,
    shape: usize,
    obstacle: usize,
    /// Mean contact force over the step [N].
    force: f64,
}

/// Rotation taking +x onto `axis`: Rapier's free revolute/prismatic axis is local x.
fn align_x(axis: &Vector3<f64>) -> Isometry3<f64> {
    let r = UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    Isometry3::from_parts(nalgebra::Translation3::identity(), r)
}

impl RapierEngine {
    /// Builds the arm at joint positions `q0` and the obstacles at their starts.
    pub fn new(robot: &Robot, q0: &[f64], obstacles: &[Obstacle], spec: &SimSpec) -> Self {
        let shapes = SceneShapes::new(robot, obstacles).ignoring(&spec.ignored_pairs);
        let mut world = PhysicsWorld::new();
        world.gravity = to_vec(&spec.gravity);
        world.integration_parameters.dt = spec.dt;
        // The key knob for motor tracking: 1 → 10 internal PGS iterations took the
        // joint-rate error from 1.5e-3 to 5.8e-5 rad/s at dt 1 ms.
        world.integration_parameters.num_internal_pgs_iterations = 10;
        world.integration_parameters.num_solver_iterations = spec.substeps;
        world.integration_parameters.normalized_prediction_distance = PREDICTION_DISTANCE;
        // A link fixed to its parent rides on the parent's body (its colliders and mass
        // moved into the parent's frame): exact for a fixed joint, and each multibody
        // link costs Rapier its share of the mass matrix, kinematics and solver every
        // step (the PA10's tool: 1 of 9 links).
        let mut host = Vec::with_capacity(robot.links.len());
        let mut offsets: Vec<Isometry3<f64>> = Vec::with_capacity(robot.links.len());
        for i in 0..robot.links.len() {
            match i.checked_sub(1).map(|k| &robot.joints()[k]) {
                Some(j) if j.kind == JointKind::Fixed => {
                    host.push(host[i - 1]);
                    offsets.push(offsets[i - 1] * j.origin);
                }
                _ => {
                    host.push(i);
                    offsets.push(Isometry3::identity());
                }
            }
        }
        let mut mass: Vec<Option<MassProperties>> = vec![None; robot.links.len()];
        for (i, link) in robot.links.iter().enumerate() {
            let (m, inertia, com) = super::mass::simulated(&link.inertial);
            let inertia = rapier3d_f64::math::Matrix::from_cols_array(&[
                inertia[(0, 0)],
                inertia[(1, 0)],
                inertia[(2, 0)],
                inertia[(0, 1)],
                inertia[(1, 1)],
                inertia[(2, 1)],
                inertia[(0, 2)],
                inertia[(1, 2)],
                inertia[(2, 2)],
            ]);
            let own = MassProperties::with_inertia_matrix(to_vec(&com.coords), m, inertia);
            let own = if host[i] == i {
                own
            } else {
                own.transform_by(&to_pose(&offsets[i]))
            };
            let slot = &mut mass[host[i]];
            *slot = Some(match slot.take() {
                Some(sum) => sum + own,
                None => own,
            });
        }
        let mut links: Vec<RigidBodyHandle> = Vec::new();
        let mut owners = HashMap::new();
        let frames = robot.forward(&vec![0.0; robot.dof()]);
        for i in 0..robot.links.len() {
            if host[i] == i {
                let builder = if i == 0 {
                    RigidBodyBuilder::fixed()
                } else {
                    RigidBodyBuilder::dynamic().can_sleep(false)
                };
                let mprops = mass[i].expect("every host link has its own mass");
                let body = builder
                    .pose(to_pose(&frames.links[i]))
                    .additional_mass_properties(mprops)
                    .build();
                links.push(world.insert_body(body));
            } else {
                links.push(links[host[i]]);
            }
            let h = links[i];
            for (si, s) in shapes.links[i].iter().enumerate() {
                let col = ColliderBuilder::new(s.shape.clone())
                    .position(to_pose(&(offsets[i] * s.local)))
                    .density(0.0)
                    .friction(0.5)
                    .active_collision_types(ActiveCollisionTypes::all())
                    .build();
                let ch = world.insert_collider(col, Some(h));
                owners.insert(ch, Owner::Link(i, si));
            }
        }
        let mut motors = Vec::new();
        let limits = robot.limits();
        let mut k = 0;
        for (i, j) in robot.joints().iter().enumerate() {
            if host[i + 1] != i + 1 {
                continue;
            }
            let align = align_x(&j.axis.into_inner());
            let mut data = match j.kind {
                JointKind::Fixed => GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES),
                JointKind::Prismatic => {
                    GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
                }
                _ => GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES),
            }
            .local_frame1(to_pose(&(offsets[i] * j.origin * align)))
            .local_frame2(to_pose(&align))
            .contacts_enabled(false)
            .build();
            let axis = if j.kind == JointKind::Prismatic {
                JointAxis::LinX
            } else {
                JointAxis::AngX
            };
            if j.kind.is_movable() {
                data.set_motor_model(axis, MotorModel::AccelerationBased);
                data.set_motor_velocity(axis, 0.0, MOTOR_FACTOR);
                data.set_motor_max_force(axis, limits[k].effort);
                k += 1;
            }
            let h = world
                .insert_multibody_joint(links[i], links[i + 1], data)
                .expect("a serial chain inserts as one multibody");
            if j.kind.is_movable() {
                motors.push((h, axis));
            }
        }
        let mut sim = RapierEngine {
            world,
            links,
            offsets,
            motors,
            shapes,
            obstacles: Vec::new(),
            owners,
            time: 0.0,
        };
        sim.init_multibody(q0);
        for o in obstacles {
            sim.add_obstacle(o);
        }
        sim
    }

    fn init_multibody(&mut self, q0: &[f64]) {
        let (h0, _) = self.motors[0];
        let bodies = &self.world.bodies;
        let (mb, _) = self
            .world
            .multibody_joints
            .get_mut(h0)
            .expect("arm multibody");
        mb.set_self_contacts_enabled(false);
        mb.forward_kinematics(bodies, true);
        mb.damping_mut().fill(0.0);
        let mut disp = vec![0.0; mb.ndofs()];
        for (k, (h, _)) in self.motors.iter().enumerate() {
            let id = self
                .world
                .multibody_joints
                .rigid_body_link(RigidBodyHandle(h.0))
                .map(|l| l.id);
            let mb = self.world.multibody_joints.get(h0).unwrap().0;
            if let Some(link) = id.and_then(|id| mb.link(id)) {
                disp[link.assembly_id()] = q0[k];
            }
        }
        let bodies = &mut self.world.bodies;
        let (mb, _) = self.world.multibody_joints.get_mut(h0).unwrap();
        mb.apply_displacements(&disp);
        mb.forward_kinematics(bodies, true);
        mb.update_rigid_bodies(bodies, false);
    }

    fn add_obstacle(&mut self, o: &Obstacle) {
        let pose = o.start_pose();
        let builder = match &o.body {
            Body::Fixed => RigidBodyBuilder::fixed(),
            Body::Kinematic(_) => RigidBodyBuilder::kinematic_position_based(),
            Body::Dynamic { velocity, .. } => RigidBodyBuilder::dynamic()
                .linvel(to_vec(velocity))
                .ccd_enabled(true)
                .can_sleep(false),
        };
        let h = self.world.insert_body(builder.pose(to_pose(&pose)).build());
        let shape = self.shapes.obstacles[self.obstacles.len()].shape.clone();
        let mut col = ColliderBuilder::new(shape)
            .active_collision_types(ActiveCollisionTypes::all())
            .restitution(0.3);
        if let Body::Dynamic { mass, .. } = &o.body {
            col = col.mass(*mass);
        } else {
            col = col.density(0.0);
        }
        let ch = self.world.insert_collider(col.build(), Some(h));
        self.owners
            .insert(ch, Owner::Obstacle(self.obstacles.len()));
        self.obstacles.push(ObstacleBody {
            handle: h,
            spec: o.clone(),
        });
    }

    /// Joint positions measured on the multibody (joint-vector order).
    fn joint_positions(&self) -> Vec<f64> {
        self.motors
            .iter()
            .map(|(h, axis)| {
                let (mb, id) = self.world.multibody_joints.get(*h).unwrap();
                let c = mb.link(id).unwrap().joint().coords();
                if *axis == JointAxis::LinX { c[0] } else { c[3] }
            })
            .collect()
    }

    /// Joint rates measured on the multibody.
    fn joint_rates(&self) -> Vec<f64> {
        self.motors
            .iter()
            .map(|(h, _)| {
                let (mb, id) = self.world.multibody_joints.get(*h).unwrap();
                mb.generalized_velocity()[mb.link(id).unwrap().assembly_id()]
            })
            .collect()
    }

    /// Velocity of obstacle `j`'s material point at world point `p` [m/s].
    fn obstacle_velocity_at(&self, j: usize, p: &Point3<f64>) -> Vector3<f64> {
        let o = &self.obstacles[j];
        match &o.spec.body {
            Body::Fixed => Vector3::zeros(),
            Body::Kinematic(m) => m.at(&o.spec.position, self.time).1,
            Body::Dynamic { .. } => {
                from_vec(self.world.bodies[o.handle].velocity_at_point(to_vec(&p.coords)))
            }
        }
    }

    /// Link–obstacle pairs whose contact carried force in the last step: a touch even
    /// when the solver kept the signed distance just above zero.
    fn contact_forces(&self) -> Vec<ContactForce> {
        let dt = self.world.integration_parameters.dt;
        let mut out = Vec::new();
        for pair in self.world.narrow_phase.contact_pairs() {
            let owners = (
                self.owners.get(&pair.collider1),
                self.owners.get(&pair.collider2),
            );
            let (link, shape, obstacle) = match owners {
                (Some(Owner::Link(l, s)), Some(Owner::Obstacle(o)))
                | (Some(Owner::Obstacle(o)), Some(Owner::Link(l, s))) => (*l, *s, *o),
                _ => continue,
            };
            if self.shapes.is_ignored(link, obstacle) {
                continue;
            }
            let impulse = pair.total_impulse_magnitude();
            if pair.has_any_active_contact() && impulse > 0.0 {
                out.push(ContactForce {
                    link,
                    shape,
                    obstacle,
                    force: impulse / dt,
                });
            }
        }
        out
    }
}

impl Engine for RapierEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Rapier
    }

    fn shapes(&self) -> &SceneShapes {
        &self.shapes
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn measure(&self, range: f64) -> Truth {
        let link_poses: Vec<Isometry3<f64>> = self
            .links
            .iter()
            .zip(&self.offsets)
            .map(|(h, offset)| from_pose(self.world.bodies[*h].position()) * offset)
            .collect();
        let obstacle_poses: Vec<Isometry3<f64>> = self
            .obstacles
            .iter()
            .map(|o| from_pose(self.world.bodies[o.handle].position()))
            .collect();
        let pairs = measure_pairs(&self.shapes, &link_poses, &obstacle_poses, range, |j, p| {
            self.obstacle_velocity_at(j, p)
        });
        // A touch: signed distance ≤ 0, or a contact that carried force; one entry per
        // (link, shape, obstacle).
        let mut touches: Vec<Touch> = touches_of(&pairs);
        for f in self.contact_forces() {
            match touches
                .iter_mut()
                .find(|c| c.link == f.link && c.shape == f.shape && c.obstacle == f.obstacle)
            {
                Some(c) => c.force = f.force,
                None => touches.push(Touch {
                    link: f.link,
                    shape: f.shape,
                    obstacle: f.obstacle,
                    depth: 0.0,
                    force: f.force,
                }),
            }
        }
        let (self_pairs, self_touches) = measure_arm(&self.shapes, &link_poses, range);
        Truth {
            exact: Sensed {
                time: self.time,
                joint_positions: self.joint_positions(),
                joint_rates: self.joint_rates(),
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
        for ((h, axis), &v) in self.motors.iter().zip(rates) {
            let v = if v.is_finite() { v } else { 0.0 };
            let (mb, id) = self.world.multibody_joints.get_mut(*h).unwrap();
            mb.link_mut(id)
                .unwrap()
                .joint
                .data
                .set_motor_velocity(*axis, v, MOTOR_FACTOR);
        }
    }

    /// Kinematic obstacles move to their pose at t + dt.
    fn advance(&mut self) {
        let t_next = self.time + self.world.integration_parameters.dt;
        for o in &self.obstacles {
            if let Body::Kinematic(m) = &o.spec.body {
                let (p, _) = m.at(&o.spec.position, t_next);
                let pose = o.spec.pose_at(p);
                self.world.bodies[o.handle].set_next_kinematic_position(to_pose(&pose));
            }
        }
        self.world.step();
        self.time = t_next;
    }

    /// The body is placed at `position` now (a kinematic body teleported, not swept: no
    /// contact impulse from the jump) and driven on from there by [`Engine::advance`].
    fn steer_obstacle(
        &mut self,
        index: usize,
        position: Point3<f64>,
        velocity: Vector3<f64>,
    ) -> Result<(), SteerError> {
        let o = super::obstacle::steer_in(
            &mut self.obstacles,
            |o| &mut o.spec,
            index,
            self.time,
            position,
            velocity,
        )?;
        let pose = to_pose(&o.spec.pose_at(position));
        let body = &mut self.world.bodies[o.handle];
        body.set_position(pose, true);
        body.set_next_kinematic_position(pose);
        Ok(())
    }
}
