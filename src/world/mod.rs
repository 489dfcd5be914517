//! World files: one TOML file is one scenario (robot, task, controller, obstacles,
//! expectations). Every error names the file, the line and column, and what was expected.

// World errors carry the file text for snippets; they are rare and on the input path.
#![allow(clippy::result_large_err, clippy::collapsible_if)]

mod error;
mod raw;
mod stress;

pub use error::WorldError;
pub use stress::{StressMotion, StressShape, StressSpec};

use crate::geometry;
use crate::motion::Motion;
use crate::robot::{Frames, Robot};
use crate::scheme::{Scheme, SchemeParams};
use crate::solver::SolverKind;
use crate::task::Task;
use nalgebra::{Point3, Unit, Vector3};
use rapier3d_f64::parry::shape::{Ball, Capsule, Cuboid, SharedShape};
use raw::{RawMotion, RawObstacle, RawShape, RawTask, RawWorld, S};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The radius given to `point` obstacles in Rapier and in queries [m].
pub const POINT_RADIUS: f64 = 1e-4;

/// An obstacle's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObstacleShape {
    /// A ball [m].
    Ball {
        /// Radius [m].
        radius: f64,
    },
    /// A box [m].
    Cuboid {
        /// Half extents [m].
        half_extents: Vector3<f64>,
    },
    /// A capsule along z [m].
    Capsule {
        /// Half length of the segment [m].
        half_height: f64,
        /// Radius [m].
        radius: f64,
    },
    /// A point (a ball of radius [`POINT_RADIUS`]).
    Point,
}

impl ObstacleShape {
    /// The parry shape.
    pub fn shared(&self) -> SharedShape {
        match *self {
            ObstacleShape::Ball { radius } => SharedShape::new(Ball::new(radius)),
            ObstacleShape::Cuboid { half_extents } => {
                SharedShape::new(Cuboid::new(geometry::to_vec(&half_extents)))
            }
            ObstacleShape::Capsule {
                half_height,
                radius,
            } => SharedShape::new(Capsule::new_z(half_height, radius)),
            ObstacleShape::Point => SharedShape::new(Ball::new(POINT_RADIUS)),
        }
    }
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
        /// Mass [kg].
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
    /// Its initial position [m].
    pub position: Point3<f64>,
    /// How it moves.
    pub body: Body,
}

/// Controller settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSpec {
    /// Which obstacle rows.
    pub scheme: Scheme,
    /// Which QP solver.
    pub solver: SolverKind,
    /// Scheme constants (c, margin, escape speed, obstacle velocity).
    pub params: SchemeParams,
    /// ε of eq. (8) [s]: the network gets dt/ε units of network time per step.
    pub epsilon: f64,
    /// K of ṙe = ṙd + K(rd − re) [1/s].
    pub feedback_gain: f64,
    /// Links checked for critical points (chain indices).
    pub links: Vec<usize>,
}

/// Simulation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSpec {
    /// Time step [s]: the control period and Rapier's step.
    pub dt: f64,
    /// Rapier substeps per step (its `num_solver_iterations`). One substep integrates
    /// the motor's rate over the whole step, as the kinematic controller assumes.
    pub substeps: usize,
    /// Gravity [m/s²].
    pub gravity: Vector3<f64>,
    /// Simulated time [s].
    pub duration: f64,
}

/// What a run must show.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Expect {
    /// No arm–obstacle contact.
    pub collision_free: Option<bool>,
    /// Largest tracking error [m].
    pub max_tracking_error: Option<f64>,
    /// Smallest clearance over all obstacles [m].
    pub min_clearance: Option<f64>,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct World {
    /// Name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The world file.
    pub file: PathBuf,
    /// The arm.
    pub robot: Robot,
    /// Initial joint positions.
    pub initial_joints: Vec<f64>,
    /// End-effector task.
    pub task: Task,
    /// Controller settings.
    pub controller: ControllerSpec,
    /// Simulation settings.
    pub sim: SimSpec,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Expectations.
    pub expect: Expect,
    /// The `[stress]` table, if any, for stress runs.
    pub stress: Option<StressSpec>,
    /// The world's TOML text after `--set` overrides (stress scenarios extend it).
    pub source: String,
}

struct Ctx<'a> {
    file: &'a PathBuf,
    text: &'a str,
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, message: impl Into<String>) -> WorldError {
        WorldError::at(self.file, self.text, Some(span), message.into())
    }

    fn positive(&self, v: &S<f64>, what: &str) -> Result<f64, WorldError> {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                format!("{what} must be a finite number > 0, got {x}"),
            ))
        }
    }

    fn non_negative(&self, v: &S<f64>, what: &str) -> Result<f64, WorldError> {
        let x = *v.get_ref();
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(
                v.span(),
                format!("{what} must be a finite number ≥ 0, got {x}"),
            ))
        }
    }

    fn finite3(&self, v: &S<[f64; 3]>, what: &str) -> Result<Vector3<f64>, WorldError> {
        let a = *v.get_ref();
        if a.iter().all(|x| x.is_finite()) {
            Ok(Vector3::from(a))
        } else {
            Err(self.err(
                v.span(),
                format!("{what} must be three finite numbers, got {a:?}"),
            ))
        }
    }

    /// Refuses a key of a tagged table (`type = kind`) that this kind does not take.
    fn only_keys(
        &self,
        kind: &str,
        table: &str,
        allowed: &[&str],
        present: &[(&str, Option<Range<usize>>)],
    ) -> Result<(), WorldError> {
        for (key, sp) in present {
            if let Some(sp) = sp
                && !allowed.contains(key)
            {
                let takes = if allowed.is_empty() {
                    "nothing else".to_string()
                } else {
                    allowed.join(", ")
                };
                return Err(self.err(
                    sp.clone(),
                    format!("`{key}` does not apply to a {kind} {table} (it takes: {takes})"),
                ));
            }
        }
        Ok(())
    }

    fn required<'b, T>(
        &self,
        v: &'b Option<S<T>>,
        table: Range<usize>,
        key: &str,
        kind: &str,
    ) -> Result<&'b S<T>, WorldError> {
        v.as_ref()
            .ok_or_else(|| self.err(table, format!("{kind} needs `{key}`")))
    }

    fn timed_points(
        &self,
        v: &S<Vec<[f64; 4]>>,
        what: &str,
    ) -> Result<Vec<(f64, Point3<f64>)>, WorldError> {
        let mut last = 0.0;
        let mut out = Vec::new();
        for p in v.get_ref() {
            if !p.iter().all(|x| x.is_finite()) || !(p[0] > last) {
                return Err(self.err(
                    v.span(),
                    format!("{what}: each point is [t, x, y, z] with finite values and t increasing from > 0; got {p:?}"),
                ));
            }
            last = p[0];
            out.push((p[0], Point3::new(p[1], p[2], p[3])));
        }
        if out.is_empty() {
            return Err(self.err(v.span(), format!("{what}: expected at least one point")));
        }
        Ok(out)
    }
}

/// Parses `value` as a TOML value, or as a string when it is not one (`scheme=none`).
fn override_value(value: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()))
}

/// Applies `key.path=value` overrides to the TOML text (a number indexes an array of
/// tables: `obstacle.0.radius`); the result is re-serialized.
fn apply_overrides(file: &Path, text: &str, sets: &[String]) -> Result<String, WorldError> {
    let table: toml::Table = toml::from_str(text)
        .map_err(|e| WorldError::at(file, text, e.span(), e.message().to_string()))?;
    let mut root = toml::Value::Table(table);
    for set in sets {
        let Some((key, value)) = set.split_once('=') else {
            return Err(WorldError::at(
                file,
                text,
                None,
                format!("--set '{set}': expected key=value, e.g. controller.scheme=none"),
            ));
        };
        let parts: Vec<&str> = key.trim().split('.').collect();
        let fail = |msg: String| WorldError::at(file, text, None, format!("--set '{set}': {msg}"));
        let mut at = &mut root;
        for (k, part) in parts.iter().enumerate() {
            let last = k + 1 == parts.len();
            at = match at {
                toml::Value::Table(t) => {
                    if last {
                        t.insert(part.to_string(), override_value(value.trim()));
                        break;
                    }
                    t.entry(part.to_string())
                        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                }
                toml::Value::Array(items) => {
                    let len = items.len();
                    let i = part
                        .parse::<usize>()
                        .ok()
                        .filter(|&i| i < len)
                        .ok_or_else(|| {
                            fail(format!(
                                "'{part}' is not an index of '{}' (it has {len} entries: 0 to {})",
                                parts[k - 1],
                                len.saturating_sub(1)
                            ))
                        })?;
                    if last {
                        items[i] = override_value(value.trim());
                        break;
                    }
                    &mut items[i]
                }
                _ => return Err(fail(format!("'{}' is not a table", parts[k - 1]))),
            };
        }
    }
    let toml::Value::Table(table) = root else {
        unreachable!("the root stays a table")
    };
    Ok(toml::to_string(&table).expect("a parsed table serializes"))
}

impl World {
    /// Loads and validates a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        Self::load_with(path, &[])
    }

    /// Loads a world file with `key=value` overrides (`controller.scheme=none`).
    pub fn load_with(path: impl AsRef<Path>, sets: &[String]) -> Result<World, WorldError> {
        let file = path.as_ref().to_path_buf();
        let text = std::fs::read_to_string(&file).map_err(|e| {
            WorldError::at(&file, "", None, format!("cannot read the world file: {e}"))
        })?;
        Self::from_str_with(&text, &file, sets)
    }

    /// Parses world text; `file` names it in errors and anchors relative paths.
    pub fn from_str_with(text: &str, file: &Path, sets: &[String]) -> Result<World, WorldError> {
        let file = file.to_path_buf();
        let owned;
        let (text, label) = if sets.is_empty() {
            (text, file.clone())
        } else {
            owned = apply_overrides(&file, text, sets)?;
            (
                owned.as_str(),
                PathBuf::from(format!("{} (with --set)", file.display())),
            )
        };
        let raw: RawWorld = toml::from_str(text)
            .map_err(|e| WorldError::at(&label, text, e.span(), e.message().trim().to_string()))?;
        let ctx = Ctx { file: &label, text };
        build(&ctx, &file, raw)
    }
}

fn build(ctx: &Ctx, file: &Path, raw: RawWorld) -> Result<World, WorldError> {
    let dir = file.parent().unwrap_or(Path::new("."));
    let r = raw.robot.get_ref();
    let urdf_path = dir.join(r.urdf.get_ref());
    let robot = Robot::from_urdf_file(
        &urdf_path,
        r.base_link.as_ref().map(|s| s.get_ref().as_str()),
        r.tip_link.as_ref().map(|s| s.get_ref().as_str()),
    )
    .map_err(|e| {
        let span = match &e {
            crate::robot::RobotError::UnknownLink { name, .. } => [&r.base_link, &r.tip_link]
                .into_iter()
                .flatten()
                .find(|s| s.get_ref() == name)
                .map_or(r.urdf.span(), |s| s.span()),
            _ => r.urdf.span(),
        };
        ctx.err(span, e.to_string())
    })?;
    let q0 = r.initial_joints.get_ref().clone();
    if q0.len() != robot.dof() {
        return Err(ctx.err(
            r.initial_joints.span(),
            format!(
                "initial_joints has {} values but the URDF chain has {} movable joints ({})",
                q0.len(),
                robot.dof(),
                robot
                    .movable_joints()
                    .map(|j| j.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    for (v, (j, l)) in q0.iter().zip(robot.movable_joints().zip(robot.limits())) {
        if !v.is_finite() || *v < l.lower || *v > l.upper {
            return Err(ctx.err(
                r.initial_joints.span(),
                format!(
                    "initial value {v} of joint '{}' is outside its limits [{}, {}]",
                    j.name, l.lower, l.upper
                ),
            ));
        }
    }
    let task = build_task(ctx, &raw.task)?;
    let controller = build_controller(ctx, &raw, &robot)?;
    let sim = build_sim(ctx, &raw, &task)?;
    let mut obstacles = Vec::new();
    for o in &raw.obstacle {
        obstacles.push(build_obstacle(ctx, o)?);
        let name = o.get_ref().name.get_ref();
        if obstacles[..obstacles.len() - 1]
            .iter()
            .any(|p: &Obstacle| &p.name == name)
        {
            return Err(ctx.err(
                o.get_ref().name.span(),
                format!("obstacle name '{name}' is used twice"),
            ));
        }
    }
    // No obstacle may start inside the arm.
    let frames = robot.forward(&q0);
    for (o, raw_o) in obstacles.iter().zip(&raw.obstacle) {
        if let Some((d, li)) = clearance(&robot, &frames, o)
            && d <= 0.0
        {
            return Err(ctx.err(
                raw_o.get_ref().position.span(),
                format!(
                    "obstacle '{}' starts inside link '{}' (penetration {:.4} m); move it out of the arm",
                    o.name, robot.links[li].name, -d
                ),
            ));
        }
    }
    let expect = raw.expect.map_or_else(Expect::default, |e| Expect {
        collision_free: e.collision_free,
        max_tracking_error: e.max_tracking_error,
        min_clearance: e.min_clearance,
    });
    Ok(World {
        name: raw.name.into_inner(),
        description: raw.description,
        file: file.to_path_buf(),
        robot,
        initial_joints: q0,
        task,
        controller,
        sim,
        obstacles,
        expect,
        stress: raw
            .stress
            .as_ref()
            .map(|st| stress::build_stress(ctx, st))
            .transpose()?,
        source: ctx.text.to_string(),
    })
}

/// Smallest signed distance [m] from obstacle `o` (at its world-file position) to the
/// arm's link shapes posed by `frames`, with the link index; None for an arm without
/// shapes.
fn clearance(robot: &Robot, frames: &Frames, o: &Obstacle) -> Option<(f64, usize)> {
    let shape = o.shape.shared();
    let pose = nalgebra::Isometry3::translation(o.position.x, o.position.y, o.position.z);
    let mut best: Option<(f64, usize)> = None;
    for (li, link) in robot.links.iter().enumerate() {
        for s in &link.shapes {
            let (ls, local) = geometry::link_shape(&s.geometry);
            let lp = frames.links[li] * s.origin * local;
            if let Some(p) = geometry::proximity(&lp, &ls, &pose, &shape, crate::control::FAR)
                && best.is_none_or(|b| p.distance < b.0)
            {
                best = Some((p.distance, li));
            }
        }
    }
    best
}

impl World {
    /// Clearance [m] of obstacle `j` from the arm at the initial joint positions, with
    /// the link it is measured to (None for an arm without shapes).
    pub fn start_clearance(&self, j: usize) -> Option<(f64, usize)> {
        let frames = self.robot.forward(&self.initial_joints);
        clearance(&self.robot, &frames, &self.obstacles[j])
    }
}

fn build_task(ctx: &Ctx, t: &S<RawTask>) -> Result<Task, WorldError> {
    let span = t.span();
    let t = t.get_ref();
    let kind = t.kind.get_ref().as_str();
    let allowed: &[&str] = match kind {
        "circle" => &["radius", "tilt_x", "duration"],
        "line" => &["to", "duration"],
        "waypoints" => &["points"],
        "hold" => &["duration"],
        _ => {
            return Err(ctx.err(
                t.kind.span(),
                format!(
                    "unknown task type '{kind}'; expected one of: circle, line, waypoints, hold"
                ),
            ));
        }
    };
    ctx.only_keys(
        kind,
        "task",
        allowed,
        &[
            ("radius", t.radius.as_ref().map(|v| v.span())),
            ("tilt_x", t.tilt_x.as_ref().map(|v| v.span())),
            ("duration", t.duration.as_ref().map(|v| v.span())),
            ("to", t.to.as_ref().map(|v| v.span())),
            ("points", t.points.as_ref().map(|v| v.span())),
        ],
    )?;
    let what = format!("a {kind} task");
    Ok(match kind {
        "circle" => Task::Circle {
            radius: ctx.positive(
                ctx.required(&t.radius, span.clone(), "radius", &what)?,
                "radius",
            )?,
            tilt_x: {
                let v = ctx.required(&t.tilt_x, span.clone(), "tilt_x", &what)?;
                if !v.get_ref().is_finite() {
                    return Err(ctx.err(v.span(), "tilt_x must be finite [rad]"));
                }
                *v.get_ref()
            },
            duration: ctx.positive(
                ctx.required(&t.duration, span, "duration", &what)?,
                "duration",
            )?,
        },
        "line" => Task::Line {
            to: Point3::from(ctx.finite3(ctx.required(&t.to, span.clone(), "to", &what)?, "to")?),
            duration: ctx.positive(
                ctx.required(&t.duration, span, "duration", &what)?,
                "duration",
            )?,
        },
        "waypoints" => Task::Waypoints {
            points: ctx.timed_points(ctx.required(&t.points, span, "points", &what)?, "points")?,
        },
        _ => Task::Hold {
            duration: ctx.positive(
                ctx.required(&t.duration, span, "duration", &what)?,
                "duration",
            )?,
        },
    })
}

fn build_controller(
    ctx: &Ctx,
    raw: &RawWorld,
    robot: &Robot,
) -> Result<ControllerSpec, WorldError> {
    let mut params = SchemeParams::default();
    let mut spec = ControllerSpec {
        scheme: Scheme::Inequality,
        solver: SolverKind::Sdnn,
        params,
        epsilon: 1e-6,
        feedback_gain: 20.0,
        links: (0..robot.links.len())
            .filter(|&i| i > 0 && !robot.links[i].shapes.is_empty())
            .collect(),
    };
    let Some(c) = &raw.controller else {
        return Ok(spec);
    };
    let c = c.get_ref();
    if let Some(s) = &c.scheme {
        spec.scheme = s
            .get_ref()
            .parse()
            .map_err(|e: String| ctx.err(s.span(), e))?;
    }
    if let Some(s) = &c.solver {
        spec.solver = s
            .get_ref()
            .parse()
            .map_err(|e: String| ctx.err(s.span(), e))?;
    }
    if let Some(v) = &c.c {
        params.c = ctx.non_negative(v, "c")?;
    }
    if let Some(v) = &c.safety_margin {
        params.safety_margin = ctx.positive(v, "safety_margin")?;
    }
    if let Some(v) = &c.escape_speed {
        params.escape_speed = ctx.non_negative(v, "escape_speed")?;
    }
    if let Some(v) = c.obstacle_velocity {
        params.obstacle_velocity = v;
    }
    spec.params = params;
    if let Some(v) = &c.epsilon {
        spec.epsilon = ctx.positive(v, "epsilon")?;
    }
    if let Some(v) = &c.feedback_gain {
        spec.feedback_gain = ctx.non_negative(v, "feedback_gain")?;
    }
    if let Some(links) = &c.links {
        spec.links = Vec::new();
        for name in links.get_ref() {
            let i = robot.link_index(name).ok_or_else(|| {
                ctx.err(
                    links.span(),
                    format!(
                        "no link named '{name}' in the chain (links: {})",
                        robot
                            .links
                            .iter()
                            .map(|l| l.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            spec.links.push(i);
        }
    }
    Ok(spec)
}

fn build_sim(ctx: &Ctx, raw: &RawWorld, task: &Task) -> Result<SimSpec, WorldError> {
    let mut sim = SimSpec {
        dt: 1e-3,
        substeps: 1,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        duration: task.duration(),
    };
    if let Some(s) = &raw.sim {
        let s = s.get_ref();
        if let Some(v) = &s.dt {
            sim.dt = ctx.positive(v, "dt")?;
            if sim.dt > 0.1 {
                return Err(ctx.err(
                    v.span(),
                    format!("dt = {} s is too large; expected at most 0.1 s", sim.dt),
                ));
            }
        }
        if let Some(v) = &s.substeps {
            let k = *v.get_ref();
            if !(1..=64).contains(&k) {
                return Err(ctx.err(
                    v.span(),
                    format!("substeps = {k}; expected an integer from 1 to 64"),
                ));
            }
            sim.substeps = k as usize;
        }
        if let Some(v) = &s.gravity {
            sim.gravity = ctx.finite3(v, "gravity")?;
        }
        if let Some(v) = &s.duration {
            sim.duration = ctx.positive(v, "duration")?;
        }
    }
    Ok(sim)
}

fn build_shape(ctx: &Ctx, s: &S<RawShape>) -> Result<ObstacleShape, WorldError> {
    let span = s.span();
    let s = s.get_ref();
    let kind = s.kind.get_ref().as_str();
    let allowed: &[&str] = match kind {
        "ball" => &["radius"],
        "cuboid" => &["half_extents"],
        "capsule" => &["half_height", "radius"],
        "point" => &[],
        _ => {
            return Err(ctx.err(
                s.kind.span(),
                format!(
                    "unknown shape type '{kind}'; expected one of: ball, cuboid, capsule, point"
                ),
            ));
        }
    };
    ctx.only_keys(
        kind,
        "shape",
        allowed,
        &[
            ("radius", s.radius.as_ref().map(|v| v.span())),
            ("half_extents", s.half_extents.as_ref().map(|v| v.span())),
            ("half_height", s.half_height.as_ref().map(|v| v.span())),
        ],
    )?;
    let what = format!("a {kind} shape");
    Ok(match kind {
        "ball" => ObstacleShape::Ball {
            radius: ctx.positive(ctx.required(&s.radius, span, "radius", &what)?, "radius")?,
        },
        "cuboid" => {
            let h = ctx.required(&s.half_extents, span, "half_extents", &what)?;
            let v = ctx.finite3(h, "half_extents")?;
            if v.min() <= 0.0 {
                return Err(ctx.err(h.span(), "half_extents must all be > 0"));
            }
            ObstacleShape::Cuboid { half_extents: v }
        }
        "capsule" => ObstacleShape::Capsule {
            half_height: ctx.non_negative(
                ctx.required(&s.half_height, span.clone(), "half_height", &what)?,
                "half_height",
            )?,
            radius: ctx.positive(ctx.required(&s.radius, span, "radius", &what)?, "radius")?,
        },
        _ => ObstacleShape::Point,
    })
}

fn build_motion(ctx: &Ctx, m: &S<RawMotion>, p0: &Point3<f64>) -> Result<Motion, WorldError> {
    let span = m.span();
    let m = m.get_ref();
    let kind = m.kind.get_ref().as_str();
    let allowed: &[&str] = match kind {
        "linear" => &["velocity"],
        "circle" => &["center", "radius", "period", "axis"],
        "sine" => &["amplitude", "period"],
        "waypoints" => &["points"],
        _ => {
            return Err(ctx.err(
                m.kind.span(),
                format!(
                    "unknown motion type '{kind}'; expected one of: linear, circle, sine, waypoints"
                ),
            ));
        }
    };
    ctx.only_keys(
        kind,
        "motion",
        allowed,
        &[
            ("velocity", m.velocity.as_ref().map(|v| v.span())),
            ("center", m.center.as_ref().map(|v| v.span())),
            ("radius", m.radius.as_ref().map(|v| v.span())),
            ("period", m.period.as_ref().map(|v| v.span())),
            ("axis", m.axis.as_ref().map(|v| v.span())),
            ("amplitude", m.amplitude.as_ref().map(|v| v.span())),
            ("points", m.points.as_ref().map(|v| v.span())),
        ],
    )?;
    let what = format!("a {kind} motion");
    Ok(match kind {
        "linear" => Motion::Linear {
            velocity: ctx.finite3(
                ctx.required(&m.velocity, span, "velocity", &what)?,
                "velocity",
            )?,
        },
        "circle" => {
            let center = Point3::from(ctx.finite3(
                ctx.required(&m.center, span.clone(), "center", &what)?,
                "center",
            )?);
            let radius = ctx.positive(
                ctx.required(&m.radius, span.clone(), "radius", &what)?,
                "radius",
            )?;
            let period = ctx.positive(
                ctx.required(&m.period, span.clone(), "period", &what)?,
                "period",
            )?;
            let axis_s = ctx.required(&m.axis, span, "axis", &what)?;
            let axis = ctx.finite3(axis_s, "axis")?;
            let Some(axis) = Unit::try_new(axis, 1e-12) else {
                return Err(ctx.err(axis_s.span(), "axis must be a non-zero vector"));
            };
            let d = p0 - center;
            let inplane = d - axis.into_inner() * axis.dot(&d);
            let start = Unit::try_new(inplane, 1e-9).unwrap_or_else(|| {
                let any = if axis.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                };
                Unit::new_normalize(axis.cross(&any))
            });
            Motion::Circle {
                center,
                radius,
                period,
                axis,
                start,
            }
        }
        "sine" => Motion::Sine {
            amplitude: ctx.finite3(
                ctx.required(&m.amplitude, span.clone(), "amplitude", &what)?,
                "amplitude",
            )?,
            period: ctx.positive(ctx.required(&m.period, span, "period", &what)?, "period")?,
        },
        _ => Motion::Waypoints {
            points: ctx.timed_points(ctx.required(&m.points, span, "points", &what)?, "points")?,
        },
    })
}

fn build_obstacle(ctx: &Ctx, o: &S<RawObstacle>) -> Result<Obstacle, WorldError> {
    let span = o.span();
    let o = o.get_ref();
    let shape = build_shape(ctx, &o.shape)?;
    let position = Point3::from(ctx.finite3(&o.position, "position")?);
    let kind = o.body.as_ref().map_or("fixed", |b| b.get_ref().as_str());
    let body_span = o.body.as_ref().map_or(span.clone(), |b| b.span());
    let misplaced = |key: &str, sp: Option<Range<usize>>| -> Result<(), WorldError> {
        match sp {
            Some(sp) => Err(ctx.err(sp, format!("`{key}` does not apply to a {kind} obstacle"))),
            None => Ok(()),
        }
    };
    let body = match kind {
        "fixed" => {
            misplaced("motion", o.motion.as_ref().map(|v| v.span()))?;
            misplaced("mass", o.mass.as_ref().map(|v| v.span()))?;
            misplaced("velocity", o.velocity.as_ref().map(|v| v.span()))?;
            Body::Fixed
        }
        "kinematic" => {
            misplaced("mass", o.mass.as_ref().map(|v| v.span()))?;
            misplaced("velocity", o.velocity.as_ref().map(|v| v.span()))?;
            let m = ctx.required(&o.motion, span, "motion", "a kinematic obstacle")?;
            Body::Kinematic(build_motion(ctx, m, &position)?)
        }
        "dynamic" => {
            misplaced("motion", o.motion.as_ref().map(|v| v.span()))?;
            let mass = ctx.positive(
                ctx.required(&o.mass, span, "mass", "a dynamic obstacle")?,
                "mass",
            )?;
            let velocity = match &o.velocity {
                Some(v) => ctx.finite3(v, "velocity")?,
                None => Vector3::zeros(),
            };
            Body::Dynamic { mass, velocity }
        }
        other => {
            return Err(ctx.err(
                body_span,
                format!("unknown body '{other}'; expected one of: fixed, kinematic, dynamic"),
            ));
        }
    };
    Ok(Obstacle {
        name: o.name.get_ref().clone(),
        shape,
        position,
        body,
    })
}
