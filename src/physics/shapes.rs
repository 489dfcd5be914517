//! The parry shapes of a scene: each link's collision shapes placed in its frame, each
//! obstacle's shape, and bounding spheres for cheap lower bounds on distances. Both
//! engines measure on these same shapes.

use super::convert::{from_vec, to_vec};
use super::{Obstacle, ObstacleShape, POINT_RADIUS};
use crate::robot::{Geometry, Robot};
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::parry::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};
use std::f64::consts::FRAC_PI_2;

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

/// The parry shape of an obstacle, in its body frame.
pub fn obstacle_shape(s: &ObstacleShape) -> SharedShape {
    match *s {
        ObstacleShape::Ball { radius } => SharedShape::new(Ball::new(radius)),
        ObstacleShape::Cuboid { half_extents } => {
            SharedShape::new(Cuboid::new(to_vec(&half_extents)))
        }
        ObstacleShape::Capsule {
            half_height,
            radius,
        } => SharedShape::new(Capsule::new_z(half_height, radius)),
        ObstacleShape::Point => SharedShape::new(Ball::new(POINT_RADIUS)),
    }
}

/// A shape's local bounding sphere as (centre, radius).
fn bounding_sphere(shape: &SharedShape) -> (Point3<f64>, f64) {
    let b = shape.compute_local_bounding_sphere();
    (Point3::from(from_vec(b.center)), b.radius)
}

/// A shape attached to a link, for distance queries.
#[derive(Clone)]
pub struct PlacedShape {
    /// The parry shape.
    pub shape: SharedShape,
    /// Its pose in the link frame.
    pub local: Isometry3<f64>,
    /// Radius about its axis (for |OC| of eq. 5) [m].
    pub radius: f64,
    /// Bounding sphere in the link frame (centre, radius): a cheap lower bound on
    /// distances before the exact query.
    pub bound: (Point3<f64>, f64),
}

impl std::fmt::Debug for PlacedShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlacedShape")
            .field("shape", &self.shape.shape_type())
            .field("local", &self.local)
            .field("radius", &self.radius)
            .finish_non_exhaustive()
    }
}

/// An obstacle's shape in its body frame, with its bounding sphere.
#[derive(Clone)]
pub struct BodyShape {
    /// The parry shape.
    pub shape: SharedShape,
    /// Bounding sphere in the body frame (centre, radius).
    pub bound: (Point3<f64>, f64),
}

impl std::fmt::Debug for BodyShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BodyShape")
            .field("shape", &self.shape.shape_type())
            .field("bound", &self.bound)
            .finish()
    }
}

/// Every shape of a scene.
#[derive(Debug, Clone)]
pub struct SceneShapes {
    /// The shapes of each chain link (empty for a link without collision geometry).
    pub links: Vec<Vec<PlacedShape>>,
    /// The shape of each obstacle.
    pub obstacles: Vec<BodyShape>,
}

impl SceneShapes {
    /// The shapes of `robot`'s links and of `obstacles`.
    pub fn new(robot: &Robot, obstacles: &[Obstacle]) -> Self {
        let links = robot
            .links
            .iter()
            .map(|link| {
                link.shapes
                    .iter()
                    .map(|s| {
                        let (shape, fix) = link_shape(&s.geometry);
                        let local = s.origin * fix;
                        let (c, r) = bounding_sphere(&shape);
                        PlacedShape {
                            bound: (local * c, r),
                            shape,
                            local,
                            radius: link_radius(&s.geometry),
                        }
                    })
                    .collect()
            })
            .collect();
        let obstacles = obstacles
            .iter()
            .map(|o| {
                let shape = obstacle_shape(&o.shape);
                BodyShape {
                    bound: bounding_sphere(&shape),
                    shape,
                }
            })
            .collect();
        SceneShapes { links, obstacles }
    }
}
