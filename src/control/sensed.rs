//! What the controller's sensors report at one instant: joint encoders, link and obstacle
//! poses, and the measured distances. The controller sees this and nothing else — never
//! an engine, nor the judge's truth (`physics::Truth`: contacts and forces).

use crate::robot::Robot;
use nalgebra::{Isometry3, Point3, Vector3};

/// Largest distance measured between a link and an obstacle \[m\]; beyond it the
/// clearance is reported as this value.
pub const FAR: f64 = 100.0;

/// The signed distance between two shapes, with witness points and the unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// Signed distance \[m\], negative when penetrating.
    pub distance: f64,
    /// Closest point on shape 1 (world) \[m\].
    pub point1: Point3<f64>,
    /// Closest point on shape 2 (world) \[m\].
    pub point2: Point3<f64>,
    /// Unit normal pointing from shape 2 toward shape 1.
    pub normal: Vector3<f64>,
}

/// One link shape–obstacle signed distance measured on the simulated bodies (shape 1
/// the link's, shape 2 the obstacle's).
#[derive(Debug, Clone, PartialEq)]
pub struct PairDistance {
    /// Chain link index.
    pub link: usize,
    /// Index of the shape among the link's collision shapes.
    pub shape: usize,
    /// Obstacle index.
    pub obstacle: usize,
    /// The closest points and normal.
    pub proximity: Proximity,
    /// Radius of the link shape involved \[m\].
    pub radius: f64,
    /// Velocity of the obstacle's material point at `proximity.point2` [m/s].
    pub obstacle_velocity: Vector3<f64>,
}

/// The signed distance between two links of a self-collision pair (see
/// [`crate::physics::self_collision_pairs`]; shape 1 on `link`, shape 2 on `other`).
#[derive(Debug, Clone, PartialEq)]
pub struct SelfDistance {
    /// Chain index of the first link.
    pub link: usize,
    /// Index of the shape among `link`'s collision shapes.
    pub shape: usize,
    /// Chain index of the second link (> `link`).
    pub other: usize,
    /// Index of the shape among `other`'s collision shapes.
    pub other_shape: usize,
    /// The closest points and normal (from `other` toward `link`).
    pub proximity: Proximity,
    /// Radius of `link`'s shape involved \[m\].
    pub radius: f64,
}

/// One sensed snapshot of the arm and the obstacles: what the controller receives (after
/// the sensors' latency and noise, [`super::Sensing`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensed {
    /// Simulated time \[s\].
    pub time: f64,
    /// Joint positions (joint-vector order) [rad or m].
    pub joint_positions: Vec<f64>,
    /// Joint rates [rad/s or m/s].
    pub joint_rates: Vec<f64>,
    /// Pose of every chain link.
    pub link_poses: Vec<Isometry3<f64>>,
    /// Pose of every obstacle.
    pub obstacle_poses: Vec<Isometry3<f64>>,
    /// The measuring range the pairs cover \[m\].
    pub range: f64,
    /// Link shape–obstacle distances, each exact: every (link, shape, obstacle) closer
    /// than `range` is here; those whose bounds stay `range` apart are not (an obstacle's
    /// clearance: `physics::clearances`).
    pub pairs: Vec<PairDistance>,
    /// Distances of the shapes of the self-collision pairs whose bounds come within the
    /// measuring range, one per shape pair, each exact (every shape pair closer than the
    /// range is here).
    pub self_pairs: Vec<SelfDistance>,
}

impl Sensed {
    /// The tool (the chain's last link origin) position \[m\].
    pub fn tool_position(&self, robot: &Robot) -> Point3<f64> {
        Point3::from(self.link_poses[robot.tip()].translation.vector)
    }

    /// Smallest measured distance between two links of a self-collision pair \[m\],
    /// [`FAR`] when no pair came within the measuring range.
    pub fn self_clearance(&self) -> f64 {
        self.self_pairs
            .iter()
            .map(|p| p.proximity.distance)
            .fold(FAR, f64::min)
    }

    /// The first NaN or infinite value in the snapshot, named; `None` when all are finite.
    pub fn non_finite(&self) -> Option<String> {
        let bad = |v: &[f64]| v.iter().position(|x| !x.is_finite());
        let iso = |p: &Isometry3<f64>| {
            p.translation.vector.iter().all(|v| v.is_finite())
                && p.rotation.coords.iter().all(|v| v.is_finite())
        };
        if !self.time.is_finite() {
            return Some("time".into());
        }
        if let Some(k) = bad(&self.joint_positions) {
            return Some(format!("joint position {k}"));
        }
        if let Some(k) = bad(&self.joint_rates) {
            return Some(format!("joint rate {k}"));
        }
        if let Some(i) = self.link_poses.iter().position(|p| !iso(p)) {
            return Some(format!("pose of link {i}"));
        }
        if let Some(j) = self.obstacle_poses.iter().position(|p| !iso(p)) {
            return Some(format!("pose of obstacle {j}"));
        }
        for p in &self.pairs {
            let pts = [p.proximity.point1, p.proximity.point2];
            if !p.proximity.distance.is_finite()
                || pts.iter().any(|q| !q.iter().all(|v| v.is_finite()))
                || !p.obstacle_velocity.iter().all(|v| v.is_finite())
            {
                return Some(format!(
                    "distance of link {} to obstacle {}",
                    p.link, p.obstacle
                ));
            }
        }
        for p in &self.self_pairs {
            let pts = [p.proximity.point1, p.proximity.point2];
            if !p.proximity.distance.is_finite()
                || pts.iter().any(|q| !q.iter().all(|v| v.is_finite()))
            {
                return Some(format!("distance of link {} to link {}", p.link, p.other));
            }
        }
        None
    }
}
