//! Obstacles as an engine receives them: shape, start position, and how the body moves.

use crate::trajectory::Motion;
use nalgebra::{Point3, Vector3};

/// The radius given to `point` obstacles in Rapier and in queries \[m\].
pub const POINT_RADIUS: f64 = 1e-4;

/// An obstacle's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl Obstacle {
    /// Where the obstacle is at t = 0: its `position`, except for a circle motion, which
    /// starts on its orbit (in the direction of `position` from the centre).
    pub fn start(&self) -> Point3<f64> {
        match &self.body {
            Body::Kinematic(m) => m.at(&self.position, 0.0).0,
            _ => self.position,
        }
    }
}
