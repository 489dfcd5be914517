//! Shapes and poses handed to parry/Rapier: conversions from the nalgebra types of the
//! math modules, and the signed-distance query both the controller and the judge use.

use crate::robot::Geometry;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};
use std::f64::consts::FRAC_PI_2;

/// nalgebra vector → glam.
pub fn to_vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// glam vector → nalgebra.
pub fn from_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra isometry → Rapier pose.
pub fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        to_vec(&iso.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// Rapier pose → nalgebra isometry.
pub fn from_pose(p: &Pose) -> Isometry3<f64> {
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::new(p.translation.x, p.translation.y, p.translation.z),
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

/// A parry shape for a URDF geometry, and the local pose that puts parry's y-axis
/// cylinders onto URDF's z axis.
pub fn link_shape(g: &Geometry) -> (SharedShape, Isometry3<f64>) {
    match *g {
        Geometry::Sphere { radius } => (SharedShape::new(Ball::new(radius)), Isometry3::identity()),
        Geometry::Box { half_extents } => (
            SharedShape::new(Cuboid::new(to_vec(&half_extents))),
            Isometry3::identity(),
        ),
        Geometry::Capsule {
            radius,
            half_length,
        } => (
            SharedShape::new(Capsule::new_z(half_length, radius)),
            Isometry3::identity(),
        ),
        Geometry::Cylinder {
            radius,
            half_length,
        } => (
            SharedShape::new(Cylinder::new(half_length, radius)),
            Isometry3::rotation(Vector3::x() * FRAC_PI_2),
        ),
    }
}

/// The radius used for |OC| of eq. (5): the shape's inscribed radius about its axis.
pub fn link_radius(g: &Geometry) -> f64 {
    match *g {
        Geometry::Sphere { radius }
        | Geometry::Capsule { radius, .. }
        | Geometry::Cylinder { radius, .. } => radius,
        Geometry::Box { half_extents } => half_extents.min(),
    }
}

/// Signed distance between two placed shapes, with witness points and the unit normal
/// from shape 2 toward shape 1. `None` when farther than `max_distance`.
#[derive(Debug, Clone, Copy)]
pub struct Proximity {
    /// Signed distance [m], negative when penetrating.
    pub distance: f64,
    /// Closest point on shape 1 (world).
    pub point1: Point3<f64>,
    /// Closest point on shape 2 (world).
    pub point2: Point3<f64>,
    /// Unit normal pointing from shape 2 toward shape 1.
    pub normal: Vector3<f64>,
}

/// parry's `contact` query: signed distance, valid also when penetrating.
pub fn proximity(
    pose1: &Isometry3<f64>,
    s1: &SharedShape,
    pose2: &Isometry3<f64>,
    s2: &SharedShape,
    max_distance: f64,
) -> Option<Proximity> {
    let c = query::contact(
        &to_pose(pose1),
        s1.as_ref(),
        &to_pose(pose2),
        s2.as_ref(),
        max_distance,
    )
    .ok()??;
    let n1 = from_vec(c.normal1);
    Some(Proximity {
        distance: c.dist,
        point1: Point3::from(from_vec(c.point1)),
        point2: Point3::from(from_vec(c.point2)),
        normal: -n1,
    })
}
