//! Obstacles as an engine receives them: shape, start position, and how the body moves.

use crate::trajectory::Motion;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use std::sync::Arc;

/// The radius given to `point` obstacles in Rapier and in queries \[m\].
pub const POINT_RADIUS: f64 = 1e-4;

/// An obstacle's shape.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleShape {
    /// A ball \[m\].
    Ball {
        /// Radius \[m\].
        radius: f64,
    },
    /// A box \[m\].
    Cuboid {
        /// Half extents \[m\].
        half_extents: Vector3<f64>,
    },
    /// A capsule along z \[m\].
    Capsule {
        /// Half length of the segment \[m\].
        half_height: f64,
        /// Radius \[m\].
        radius: f64,
    },
    /// A point (a ball of radius [`POINT_RADIUS`]).
    Point,
    /// The convex hull of a mesh's vertices, in the body frame \[m\] (a mesh file read
    /// and scaled by the world loader; collided with and measured as its hull).
    Mesh {
        /// The vertices (at least four spanning a volume).
        vertices: Arc<[Point3<f64>]>,
        /// The mesh file's name, for reports.
        source: Arc<str>,
    },
}

/// How an obstacle's body moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Body {
    /// Never moves.
    Fixed,
    /// Moves on a prescribed path, unaffected by contacts.
    Kinematic(Motion),
    /// Moved by physics (gravity, contacts) from an initial velocity.
    Dynamic {
        /// Mass \[kg\].
        mass: f64,
        /// Initial velocity [m/s].
        velocity: Vector3<f64>,
    },
}

/// One obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Its name in reports.
    pub name: String,
    /// Its shape.
    pub shape: ObstacleShape,
    /// Its initial position \[m\].
    pub position: Point3<f64>,
    /// How it moves.
    pub body: Body,
    /// Its body frame's orientation in the world frame, kept along any motion (bodies
    /// translate without turning; a dynamic one turns as physics moves it).
    pub orientation: UnitQuaternion<f64>,
}

impl Obstacle {
    /// An obstacle named `name` of `shape` starting at `position`, moving as `body`,
    /// unrotated.
    pub fn new(
        name: impl Into<String>,
        shape: ObstacleShape,
        position: Point3<f64>,
        body: Body,
    ) -> Self {
        Obstacle {
            name: name.into(),
            shape,
            position,
            body,
            orientation: UnitQuaternion::identity(),
        }
    }

    /// Its pose at t = 0: [`Obstacle::start`] and its orientation.
    pub fn start_pose(&self) -> nalgebra::Isometry3<f64> {
        self.pose_at(self.start())
    }

    /// Its pose with its origin at `p`, in its orientation.
    pub fn pose_at(&self, p: Point3<f64>) -> nalgebra::Isometry3<f64> {
        nalgebra::Isometry3::from_parts(p.coords.into(), self.orientation)
    }

    /// From time `t` \[s\] on, a kinematic obstacle moves at constant `velocity` [m/s]
    /// from `position` \[m\] (its prescribed motion replaced: a caller steering it between
    /// steps); a fixed or dynamic one cannot be steered.
    pub fn steer(
        &mut self,
        t: f64,
        position: Point3<f64>,
        velocity: Vector3<f64>,
    ) -> Result<(), SteerError> {
        if !matches!(self.body, Body::Kinematic(_)) {
            return Err(SteerError::NotKinematic {
                name: self.name.clone(),
                body: match self.body {
                    Body::Fixed => "fixed",
                    _ => "dynamic",
                },
            });
        }
        if !(position.coords.iter().chain(velocity.iter())).all(|v| v.is_finite()) {
            return Err(SteerError::NonFinite {
                name: self.name.clone(),
            });
        }
        self.body = Body::Kinematic(Motion::Linear { velocity });
        self.position = position - velocity * t;
        Ok(())
    }

    /// Where the obstacle is at t = 0: its `position`, except for a circle motion, which
    /// starts on its orbit (in the direction of `position` from the centre).
    pub fn start(&self) -> Point3<f64> {
        match &self.body {
            Body::Kinematic(m) => m.at(&self.position, 0.0).0,
            _ => self.position,
        }
    }
}

/// An obstacle that cannot be steered ([`Obstacle::steer`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SteerError {
    /// No obstacle of that index.
    #[error("no obstacle {index}: the world has {count}")]
    NoSuch {
        /// The index asked for.
        index: usize,
        /// How many obstacles there are.
        count: usize,
    },
    /// A fixed or dynamic body: only a kinematic one follows a prescribed motion.
    #[error(
        "obstacle {name} is a {body} body; only a kinematic one (body = \"kinematic\") can be steered"
    )]
    NotKinematic {
        /// Its name.
        name: String,
        /// `fixed` or `dynamic`.
        body: &'static str,
    },
    /// A position or velocity that is not finite.
    #[error("obstacle {name}: position and velocity must be finite numbers")]
    NonFinite {
        /// Its name.
        name: String,
    },
}

/// Item `index` of an engine's obstacles (`spec` its [`Obstacle`]) steered as
/// [`Obstacle::steer`] does; the item, for the engine to place its body.
pub(crate) fn steer_in<T>(
    items: &mut [T],
    spec: impl Fn(&mut T) -> &mut Obstacle,
    index: usize,
    t: f64,
    position: Point3<f64>,
    velocity: Vector3<f64>,
) -> Result<&mut T, SteerError> {
    let count = items.len();
    let item = items
        .get_mut(index)
        .ok_or(SteerError::NoSuch { index, count })?;
    spec(item).steer(t, position, velocity)?;
    Ok(item)
}
