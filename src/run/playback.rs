//! What a 3D playback needs from a run, recorded from the simulated bodies: link and
//! obstacle shapes once, then per frame their poses, the desired and actual end-effector
//! positions, the critical points, and the touching pairs. Written as `playback.json`.

use super::StepRecord;
use crate::control::Measurement;
use crate::physics::{SceneShapes, from_vec};
use crate::world::World;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::parry::shape::SharedShape;
use serde::{Deserialize, Serialize};

/// A pose as [x, y, z, qx, qy, qz, qw].
pub type PackedPose = [f32; 7];

fn pose(iso: &Isometry3<f64>) -> PackedPose {
    let (t, q) = (iso.translation.vector, iso.rotation.coords);
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w].map(|v| v as f32)
}

/// A shape as three.js builds it: capsules and cylinders along their local y axis; a
/// hull as its triangles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeView {
    /// "ball", "capsule", "cylinder", "cuboid" or "hull".
    pub kind: String,
    /// Radius [m] (ball, capsule, cylinder).
    pub radius: f32,
    /// Half length of the axis [m] (capsule: of its segment; cylinder).
    pub half_height: f32,
    /// Half extents [m] (cuboid).
    pub half_extents: [f32; 3],
    /// PackedPose in the body frame.
    pub pose: PackedPose,
    /// Vertices [m] in the shape's frame (hull).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside (hull).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub triangles: Vec<[u32; 3]>,
}

/// A body's name and shapes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyView {
    /// Link or obstacle name.
    pub name: String,
    /// Its shapes.
    pub shapes: Vec<ShapeView>,
}

/// One frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Simulated time [s].
    pub t: f32,
    /// PackedPose of each link in [`Playback::links`].
    pub links: Vec<PackedPose>,
    /// PackedPose of each obstacle.
    pub obstacles: Vec<PackedPose>,
    /// Desired end-effector position.
    pub desired: [f32; 3],
    /// Simulated end-effector position.
    pub actual: [f32; 3],
    /// Critical points used by the QP of this step: [link point xyz, obstacle point xyz].
    pub critical: Vec<[f32; 6]>,
    /// Touching pairs: [index into links, obstacle index].
    pub contacts: Vec<[usize; 2]>,
    /// Tracking error [m].
    pub tracking_error: f32,
    /// Smallest clearance [m].
    pub clearance: f32,
}

/// A run's playback.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Playback {
    /// World name.
    pub world: String,
    /// Scheme and solver.
    pub controller: String,
    /// Safety margin [m].
    pub safety_margin: f32,
    /// Links that have shapes.
    pub links: Vec<BodyView>,
    /// Obstacles.
    pub obstacles: Vec<BodyView>,
    /// Frames, at most [`Playback::FPS`] per simulated second plus every touching step.
    pub frames: Vec<Frame>,
    #[serde(skip)]
    link_index: Vec<usize>,
    #[serde(skip)]
    every: usize,
    #[serde(skip)]
    step: usize,
}

fn shape_view(shape: &SharedShape, local: &Isometry3<f64>) -> ShapeView {
    let mut v = ShapeView {
        kind: "ball".into(),
        radius: 0.0,
        half_height: 0.0,
        half_extents: [0.0; 3],
        pose: pose(local),
        vertices: Vec::new(),
        triangles: Vec::new(),
    };
    if let Some(b) = shape.as_ball() {
        v.radius = b.radius as f32;
    } else if let Some(c) = shape.as_capsule() {
        let (a, b) = (from_vec(c.segment.a), from_vec(c.segment.b));
        let axis = b - a;
        let rot = UnitQuaternion::rotation_between(&Vector3::y(), &axis)
            .unwrap_or_else(UnitQuaternion::identity);
        let mid = Translation3::from((a + b) * 0.5);
        v.kind = "capsule".into();
        v.radius = c.radius as f32;
        v.half_height = (0.5 * axis.norm()) as f32;
        v.pose = pose(&(local * Isometry3::from_parts(mid, rot)));
    } else if let Some(c) = shape.as_cylinder() {
        v.kind = "cylinder".into();
        v.radius = c.radius as f32;
        v.half_height = c.half_height as f32;
    } else if let Some(c) = shape.as_cuboid() {
        v.kind = "cuboid".into();
        let h = from_vec(c.half_extents);
        v.half_extents = [h.x as f32, h.y as f32, h.z as f32];
    } else if let Some(c) = shape.as_convex_polyhedron() {
        v.kind = "hull".into();
        let (points, triangles) = c.to_trimesh();
        v.vertices = points
            .iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect();
        v.triangles = triangles;
    }
    v
}

impl Playback {
    /// Frames per simulated second kept (touching steps are always kept).
    pub const FPS: f64 = 50.0;

    /// The shapes of the simulated arm and obstacles; no frame yet.
    pub fn new(w: &World, scene: &SceneShapes) -> Playback {
        let mut links = Vec::new();
        let mut link_index = Vec::new();
        for (i, l) in w.robot.links.iter().enumerate() {
            let shapes: Vec<ShapeView> = scene.links[i]
                .iter()
                .map(|s| shape_view(&s.shape, &s.local))
                .collect();
            if !shapes.is_empty() {
                links.push(BodyView {
                    name: l.name.clone(),
                    shapes,
                });
                link_index.push(i);
            }
        }
        let obstacles = w
            .obstacles
            .iter()
            .zip(&scene.obstacles)
            .map(|(o, s)| BodyView {
                name: o.name.clone(),
                shapes: vec![shape_view(&s.shape, &Isometry3::identity())],
            })
            .collect();
        Playback {
            world: w.name.clone(),
            controller: format!("{}, {}", w.controller.scheme, w.controller.solver),
            safety_margin: w.controller.params.safety_margin as f32,
            links,
            obstacles,
            frames: Vec::new(),
            link_index,
            every: ((1.0 / Self::FPS / w.sim.dt).round() as usize).max(1),
            step: 0,
        }
    }

    /// Records the state measured after a step (every n-th step, and every touching one).
    pub fn record(&mut self, m: &Measurement, r: &StepRecord) {
        self.step += 1;
        if !self.step.is_multiple_of(self.every) && r.contacts.is_empty() {
            return;
        }
        let f = |p: &nalgebra::Point3<f64>| [p.x as f32, p.y as f32, p.z as f32];
        self.frames.push(Frame {
            t: r.time as f32,
            links: self
                .link_index
                .iter()
                .map(|&i| pose(&m.link_poses[i]))
                .collect(),
            obstacles: m.obstacle_poses.iter().map(pose).collect(),
            desired: f(&r.desired),
            actual: f(&r.actual),
            critical: r
                .command
                .critical_points
                .iter()
                .map(|c| {
                    let (a, b) = (f(&c.link_point), f(&c.obstacle_point));
                    [a[0], a[1], a[2], b[0], b[1], b[2]]
                })
                .collect(),
            contacts: r
                .contacts
                .iter()
                .filter_map(|&(l, o)| self.link_index.iter().position(|&i| i == l).map(|k| [k, o]))
                .collect(),
            tracking_error: r.tracking_error as f32,
            clearance: r.clearance.iter().copied().fold(f64::INFINITY, f64::min) as f32,
        });
    }
}
