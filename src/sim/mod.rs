//! The thin Rapier adapter: the arm as a multibody with velocity motors on a fixed base,
//! obstacles as fixed, kinematic or dynamic bodies. It reports poses, joint states and
//! signed distances measured on the simulated bodies.

use crate::geometry::{self, from_pose, from_vec, to_pose, to_vec};
use crate::robot::JointKind;
use crate::world::{Body, Obstacle, World};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rapier3d_f64::parry::shape::SharedShape;
use rapier3d_f64::prelude::*;
use std::collections::HashMap;

/// Motor damping factor: stiff velocity tracking (shared/RAPIER_NOTES.md).
const MOTOR_FACTOR: f64 = 1e6;
/// Mass given to links the URDF leaves massless, so the multibody stays regular [kg].
const MIN_LINK_MASS: f64 = 0.01;

/// A shape attached to a simulated link, for distance queries.
#[derive(Clone)]
pub struct PlacedShape {
    /// The parry shape.
    pub shape: SharedShape,
    /// Its pose in the link frame.
    pub local: Isometry3<f64>,
    /// Radius about its axis (for |OC| of eq. 5).
    pub radius: f64,
    /// Bounding sphere in the link frame (centre, radius): a cheap lower bound on
    /// distances before the exact query.
    pub bound: (Point3<f64>, f64),
}

/// A shape's local bounding sphere as (centre, radius).
fn bounding_sphere(shape: &SharedShape) -> (Point3<f64>, f64) {
    let b = shape.compute_local_bounding_sphere();
    (Point3::from(from_vec(b.center)), b.radius)
}

struct ObstacleBody {
    handle: RigidBodyHandle,
    shape: SharedShape,
    bound: (Point3<f64>, f64),
    spec: Obstacle,
}

/// A running physics world.
pub struct Simulation {
    world: PhysicsWorld,
    /// Body of each chain link.
    links: Vec<RigidBodyHandle>,
    /// Multibody handle of each movable joint (joint-vector order), and its axis.
    motors: Vec<(MultibodyJointHandle, JointAxis)>,
    link_shapes: Vec<Vec<PlacedShape>>,
    obstacles: Vec<ObstacleBody>,
    owners: HashMap<ColliderHandle, Owner>,
    time: f64,
}

/// What a collider belongs to.
#[derive(Debug, Clone, Copy)]
enum Owner {
    Link(usize),
    Obstacle(usize),
}

/// A link–obstacle contact through which Rapier's solver pushed in the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Chain link index.
    pub link: usize,
    /// Obstacle index.
    pub obstacle: usize,
    /// Mean contact force over the step [N].
    pub force: f64,
}

/// Rotation taking +x onto `axis`: Rapier's free revolute/prismatic axis is local x.
fn align_x(axis: &Vector3<f64>) -> Isometry3<f64> {
    let r = UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    Isometry3::from_parts(nalgebra::Translation3::identity(), r)
}

impl Simulation {
    /// Builds the arm and the obstacles of `w`, the arm at its initial joint positions.
    pub fn new(w: &World) -> Simulation {
        let robot = &w.robot;
        let mut world = PhysicsWorld::new();
        world.gravity = to_vec(&w.sim.gravity);
        world.integration_parameters.dt = w.sim.dt;
        world.integration_parameters.num_internal_pgs_iterations = 10;
        world.integration_parameters.num_solver_iterations = w.sim.substeps;
        let mut links = Vec::new();
        let mut link_shapes = Vec::new();
        let mut owners = HashMap::new();
        let frames = robot.forward(&vec![0.0; robot.dof()]);
        for (i, link) in robot.links.iter().enumerate() {
            let builder = if i == 0 {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic().can_sleep(false)
            };
            let inert = &link.inertial;
            let (mass, inertia) = if inert.mass > 0.0 {
                (inert.mass, inert.inertia)
            } else {
                (MIN_LINK_MASS, nalgebra::Matrix3::identity() * 1e-6)
            };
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
            let mprops =
                MassProperties::with_inertia_matrix(to_vec(&inert.com.coords), mass, inertia);
            let body = builder
                .pose(to_pose(&frames.links[i]))
                .additional_mass_properties(mprops)
                .build();
            let h = world.insert_body(body);
            let mut placed = Vec::new();
            for s in &link.shapes {
                let (shape, fix) = geometry::link_shape(&s.geometry);
                let local = s.origin * fix;
                let col = ColliderBuilder::new(shape.clone())
                    .position(to_pose(&local))
                    .density(0.0)
                    .friction(0.5)
                    .active_collision_types(ActiveCollisionTypes::all())
                    .build();
                let ch = world.insert_collider(col, Some(h));
                owners.insert(ch, Owner::Link(i));
                let (c, r) = bounding_sphere(&shape);
                placed.push(PlacedShape {
                    bound: (local * c, r),
                    shape,
                    local,
                    radius: geometry::link_radius(&s.geometry),
                });
            }
            links.push(h);
            link_shapes.push(placed);
        }
        let mut motors = Vec::new();
        let limits = robot.limits();
        let mut k = 0;
        for (i, j) in robot.joints.iter().enumerate() {
            let align = align_x(&j.axis.into_inner());
            let mut data = match j.kind {
                JointKind::Fixed => GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES),
                JointKind::Prismatic => {
                    GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
                }
                _ => GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES),
            }
            .local_frame1(to_pose(&(j.origin * align)))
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
        let mut sim = Simulation {
            world,
            links,
            motors,
            link_shapes,
            obstacles: Vec::new(),
            owners,
            time: 0.0,
        };
        sim.init_multibody(&w.initial_joints);
        for o in &w.obstacles {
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
        let pose = Isometry3::translation(o.position.x, o.position.y, o.position.z);
        let builder = match &o.body {
            Body::Fixed => RigidBodyBuilder::fixed(),
            Body::Kinematic(_) => RigidBodyBuilder::kinematic_position_based(),
            Body::Dynamic { velocity, .. } => RigidBodyBuilder::dynamic()
                .linvel(to_vec(velocity))
                .ccd_enabled(true)
                .can_sleep(false),
        };
        let h = self.world.insert_body(builder.pose(to_pose(&pose)).build());
        let shape = o.shape.shared();
        let mut col = ColliderBuilder::new(shape.clone())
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
            bound: bounding_sphere(&shape),
            shape,
            spec: o.clone(),
        });
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Joint positions measured on the multibody (joint-vector order).
    pub fn joint_positions(&self) -> Vec<f64> {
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
    pub fn joint_rates(&self) -> Vec<f64> {
        self.motors
            .iter()
            .map(|(h, _)| {
                let (mb, id) = self.world.multibody_joints.get(*h).unwrap();
                mb.generalized_velocity()[mb.link(id).unwrap().assembly_id()]
            })
            .collect()
    }

    /// Pose of chain link `i` as simulated.
    pub fn link_pose(&self, i: usize) -> Isometry3<f64> {
        from_pose(self.world.bodies[self.links[i]].position())
    }

    /// The collision shapes of chain link `i`.
    pub fn link_shapes(&self, i: usize) -> &[PlacedShape] {
        &self.link_shapes[i]
    }

    /// Number of obstacles.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Pose and shape of obstacle `j`.
    pub fn obstacle(&self, j: usize) -> (Isometry3<f64>, &SharedShape) {
        let o = &self.obstacles[j];
        (from_pose(self.world.bodies[o.handle].position()), &o.shape)
    }

    /// World centre and radius of a sphere enclosing obstacle `j`.
    pub fn obstacle_bound(&self, j: usize) -> (Point3<f64>, f64) {
        let o = &self.obstacles[j];
        let pose = from_pose(self.world.bodies[o.handle].position());
        (pose * o.bound.0, o.bound.1)
    }

    /// Velocity of obstacle `j`'s material point at world point `p` [m/s].
    pub fn obstacle_velocity_at(&self, j: usize, p: &Point3<f64>) -> Vector3<f64> {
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
    pub fn contact_forces(&self) -> Vec<ContactForce> {
        let dt = self.world.integration_parameters.dt;
        let mut out = Vec::new();
        for pair in self.world.narrow_phase.contact_pairs() {
            let owners = (
                self.owners.get(&pair.collider1),
                self.owners.get(&pair.collider2),
            );
            let (link, obstacle) = match owners {
                (Some(Owner::Link(l)), Some(Owner::Obstacle(o)))
                | (Some(Owner::Obstacle(o)), Some(Owner::Link(l))) => (*l, *o),
                _ => continue,
            };
            let impulse = pair.total_impulse_magnitude();
            if pair.has_any_active_contact() && impulse > 0.0 {
                out.push(ContactForce {
                    link,
                    obstacle,
                    force: impulse / dt,
                });
            }
        }
        out
    }

    /// Sets the joint-velocity motor targets (rad/s or m/s); non-finite values become 0.
    pub fn set_joint_rate_targets(&mut self, rates: &[f64]) {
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

    /// Advances one time step; kinematic obstacles move to their pose at t + dt.
    pub fn step(&mut self) {
        let t_next = self.time + self.world.integration_parameters.dt;
        for o in &self.obstacles {
            if let Body::Kinematic(m) = &o.spec.body {
                let (p, _) = m.at(&o.spec.position, t_next);
                let pose = Isometry3::translation(p.x, p.y, p.z);
                self.world.bodies[o.handle].set_next_kinematic_position(to_pose(&pose));
            }
        }
        self.world.step();
        self.time = t_next;
    }
}
