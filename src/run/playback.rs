//! What a 3D playback needs from a run, recorded from the simulated bodies: link and
//! obstacle shapes (and the obstacles' safety-margin shells) once, then per frame their
//! poses, the desired and actual end-effector positions, the critical points, the
//! clearances and the touching pairs, from the start (t = 0) on. Written as
//! `playback.json`.

use super::StepRecord;
use crate::control::{FAR, SafeAction, Sensed};
use crate::physics::{ObstacleShape, SceneShapes, from_vec};
use crate::solver::Status;
use crate::world::World;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::parry::shape::{Ball, Capsule, SharedShape};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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
    /// "ball", "point" (a point obstacle: a ball of radius
    /// [`POINT_RADIUS`](crate::physics::POINT_RADIUS)), "capsule", "cylinder", "cuboid"
    /// or "hull".
    pub kind: String,
    /// Radius \[m\] (ball, capsule, cylinder).
    pub radius: f32,
    /// Half length of the axis \[m\] (capsule: of its segment; cylinder).
    pub half_height: f32,
    /// Half extents \[m\] (cuboid).
    pub half_extents: [f32; 3],
    /// PackedPose in the body frame.
    pub pose: PackedPose,
    /// Vertices \[m\] in the shape's frame (hull).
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
    /// An obstacle's shapes grown by the safety margin, in the body frame: where a link
    /// surface may not enter. A ball (or point) of radius r gives a ball of radius
    /// r + margin and a capsule one of radius r + margin (both exact); a cuboid gives the
    /// hull of its corners offset by the margin in 114 directions (the rounded box,
    /// inscribed, within 4 % of the margin). Empty for links.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub margin_shell: Vec<ShapeView>,
    /// An environment body (`[[environment]]`: drawn greyer); absent (false) for links
    /// and obstacles.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub environment: bool,
}

/// One frame: the state measured at `t` (the first frame at t = 0, before any step).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Simulated time \[s\].
    pub t: f32,
    /// PackedPose of each link in [`Playback::links`].
    pub links: Vec<PackedPose>,
    /// PackedPose of each obstacle.
    pub obstacles: Vec<PackedPose>,
    /// Desired end-effector position \[m\].
    pub desired: [f32; 3],
    /// Simulated end-effector position \[m\].
    pub actual: [f32; 3],
    /// Critical points used by the QP of the step that ended at `t` (so computed from
    /// what the controller saw a step earlier): [link point xyz, partner point xyz] \[m\],
    /// the partner an obstacle or, for self pairs, another link. At t = 0 those of the
    /// first command, which is computed from the t = 0 measurement.
    pub critical: Vec<[f32; 6]>,
    /// Touching pairs: [index into links, obstacle index].
    pub contacts: Vec<[usize; 2]>,
    /// Tracking error |desired − actual| \[m\].
    pub tracking_error: f32,
    /// Smallest clearance over the obstacles \[m\] (100 m, the cap, without obstacles);
    /// the environment bodies' are in `clearances` only.
    pub clearance: f32,
    /// Clearance per body, in the order of [`Playback::obstacles`] (obstacles, then
    /// environment bodies) \[m\] (capped at 100 m).
    #[serde(default)]
    pub clearances: Vec<f32>,
    /// How the main QP of the step that ended at `t` ended (`solved`, `infeasible`,
    /// `not_converged`, `not_built`; `start` at t = 0), as trace.csv's `status`. Empty in
    /// a playback written before frames carried it.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub status: String,
    /// That step's safe action (`none`, `track`, `avoid`, `relax`, `hold`), as
    /// trace.csv's `safe_action`.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub safe_action: String,
}

/// A run's playback.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Playback {
    /// World name.
    pub world: String,
    /// Scheme and solver.
    pub controller: String,
    /// Safety margin \[m\].
    pub safety_margin: f32,
    /// Links that have shapes.
    pub links: Vec<BodyView>,
    /// Obstacles, then the environment bodies (`environment` set).
    pub obstacles: Vec<BodyView>,
    /// Frames: the start (t = 0), then at most [`Playback::FPS`] per simulated second
    /// plus every touching step and every step whose status or safe action differs from
    /// the step before (so each frame's status holds until the next frame).
    pub frames: Vec<Frame>,
    #[serde(skip)]
    link_index: Vec<usize>,
    /// How many of `obstacles` are obstacles (the rest: environment bodies).
    #[serde(skip)]
    obstacle_count: usize,
    #[serde(skip)]
    every: usize,
    #[serde(skip)]
    step: usize,
    /// The previous step's status and safe action.
    #[serde(skip)]
    last: Option<(Status, SafeAction)>,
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

/// The direction set of the cuboid shell: 7 rings of 16 (every π/8 in latitude and
/// longitude) and the two poles, so the six face normals are among them.
fn shell_directions() -> Vec<Vector3<f64>> {
    let mut d = vec![Vector3::z(), -Vector3::z()];
    for i in -3..=3 {
        let lat = f64::from(i) * PI / 8.0;
        for j in 0..16 {
            let lon = f64::from(j) * PI / 8.0;
            d.push(Vector3::new(
                lat.cos() * lon.cos(),
                lat.cos() * lon.sin(),
                lat.sin(),
            ));
        }
    }
    d
}

/// An obstacle shape grown by `margin` (see [`BodyView::margin_shell`]).
fn margin_shell(shape: &SharedShape, margin: f64) -> Option<ShapeView> {
    let local = Isometry3::identity();
    let grown = if let Some(b) = shape.as_ball() {
        SharedShape::new(Ball::new(b.radius + margin))
    } else if let Some(c) = shape.as_capsule() {
        SharedShape::new(Capsule::new(c.segment.a, c.segment.b, c.radius + margin))
    } else if let Some(c) = shape.as_cuboid() {
        let h = from_vec(c.half_extents);
        let dirs = shell_directions();
        let mut points = Vec::with_capacity(8 * dirs.len());
        for corner in 0..8 {
            let sign = |k: usize| if corner >> k & 1 == 1 { 1.0 } else { -1.0 };
            let v = Vector3::new(sign(0) * h.x, sign(1) * h.y, sign(2) * h.z);
            points.extend(dirs.iter().map(|u| {
                let p = v + u * margin;
                rapier3d_f64::math::Vector::new(p.x, p.y, p.z)
            }));
        }
        SharedShape::convex_hull(&points)?
    } else if let Some(c) = shape.as_convex_polyhedron() {
        // a mesh body's hull: each vertex offset as the cuboid's corners are
        let dirs = shell_directions();
        let mut points = Vec::with_capacity(c.points().len() * dirs.len());
        for v in c.points() {
            let v = from_vec(*v);
            points.extend(dirs.iter().map(|u| {
                let p = v + u * margin;
                rapier3d_f64::math::Vector::new(p.x, p.y, p.z)
            }));
        }
        SharedShape::convex_hull(&points)?
    } else {
        return None;
    };
    Some(shape_view(&grown, &local))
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
                    margin_shell: Vec::new(),
                    environment: false,
                });
                link_index.push(i);
            }
        }
        let obstacles = w
            .bodies()
            .iter()
            .zip(&scene.obstacles)
            .enumerate()
            .map(|(j, (o, s))| {
                let mut view = shape_view(&s.shape, &Isometry3::identity());
                if o.shape == ObstacleShape::Point {
                    view.kind = "point".into();
                }
                BodyView {
                    name: o.name.clone(),
                    shapes: vec![view],
                    margin_shell: margin_shell(&s.shape, w.controller.params.safety_margin)
                        .into_iter()
                        .collect(),
                    environment: w.is_environment(j),
                }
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
            obstacle_count: w.obstacles.len(),
            every: ((1.0 / Self::FPS / w.sim.dt).round() as usize).max(1),
            step: 0,
            last: None,
        }
    }

    /// As [`Playback::new`], with the start frame: `m`, the measurement at t = 0 before
    /// any step, judged in `start` ([`Runner::start_record`](super::Runner::start_record));
    /// its critical points come with the first [`Playback::record`].
    pub fn starting(w: &World, scene: &SceneShapes, m: &Sensed, start: &StepRecord) -> Playback {
        let mut p = Playback::new(w, scene);
        let frame = p.frame(
            m,
            &start.desired,
            &start.actual,
            &[],
            &start.contacts,
            &start.clearance,
        );
        p.frames.push(Frame {
            status: crate::run::trace::col::START.into(),
            safe_action: SafeAction::None.name().into(),
            ..frame
        });
        p
    }

    /// Records the state measured after a step (every n-th step, and every touching one).
    pub fn record(&mut self, m: &Sensed, r: &StepRecord) {
        self.step += 1;
        let critical = r.command.critical_points.iter().map(|c| {
            let (a, b) = (c.link_point, c.obstacle_point);
            [a.x, a.y, a.z, b.x, b.y, b.z].map(|v| v as f32)
        });
        if self.step == 1
            && let Some(start) = self.frames.first_mut()
        {
            // the first command is computed from the start measurement
            start.critical = critical.clone().collect();
        }
        let now = (r.command.report.status, r.command.safe_action);
        let changed = self.last.unwrap_or((Status::Solved, SafeAction::None)) != now;
        self.last = Some(now);
        if !self.step.is_multiple_of(self.every) && r.contacts.is_empty() && !changed {
            return;
        }
        let critical: Vec<[f32; 6]> = critical.collect();
        let frame = self.frame(
            m,
            &r.desired,
            &r.actual,
            &critical,
            &r.contacts,
            &r.clearance,
        );
        self.frames.push(Frame {
            status: now.0.to_string(),
            safe_action: now.1.name().into(),
            ..frame
        });
    }

    /// A frame of `m` with what the run judged of it.
    fn frame(
        &self,
        m: &Sensed,
        desired: &Point3<f64>,
        actual: &Point3<f64>,
        critical: &[[f32; 6]],
        contacts: &[(usize, usize)],
        clearance: &[f64],
    ) -> Frame {
        let f = |p: &Point3<f64>| [p.x as f32, p.y as f32, p.z as f32];
        Frame {
            t: m.time as f32,
            links: self
                .link_index
                .iter()
                .map(|&i| pose(&m.link_poses[i]))
                .collect(),
            obstacles: m.obstacle_poses.iter().map(pose).collect(),
            desired: f(desired),
            actual: f(actual),
            critical: critical.to_vec(),
            contacts: contacts
                .iter()
                .filter_map(|&(l, o)| self.link_index.iter().position(|&i| i == l).map(|k| [k, o]))
                .collect(),
            tracking_error: (desired - actual).norm() as f32,
            clearance: clearance[..self.obstacle_count.min(clearance.len())]
                .iter()
                .copied()
                .fold(FAR, f64::min) as f32,
            clearances: clearance.iter().map(|&c| c as f32).collect(),
            status: String::new(),
            safe_action: String::new(),
        }
    }
}
