//! The `[task]`, `[controller]` and `[sim]` tables.

use super::ctx::Ctx;
use super::raw::{RawTask, RawWorld, S};
use super::{Judge, WorldError};
use crate::control::{ControllerSpec, Sensing};
use crate::physics::{EngineKind, SimSpec};
use crate::robot::Robot;
use crate::scheme::Scheme;
use crate::trajectory::{Orientation, Task};
use nalgebra::{Point3, UnitQuaternion};

pub(super) fn build_task(ctx: &Ctx, t: &S<RawTask>) -> Result<Task, WorldError> {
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
                ctx.finite(v, "tilt_x [rad]")?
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

/// `[task] orientation`: "free" (default, m = 3), "hold", or — for a waypoints task —
/// one [roll, pitch, yaw] [rad] (URDF's fixed-axis rpy) per waypoint, reached at its time.
pub(super) fn build_orientation(
    ctx: &Ctx,
    t: &S<RawTask>,
    task: &Task,
) -> Result<Orientation, WorldError> {
    let Some(v) = &t.get_ref().orientation else {
        return Ok(Orientation::Free);
    };
    let expected = "orientation must be \"free\", \"hold\", or (for a waypoints task) one [roll, pitch, yaw] in rad per waypoint";
    match v.get_ref() {
        toml::Value::String(s) if s == "free" => Ok(Orientation::Free),
        toml::Value::String(s) if s == "hold" => Ok(Orientation::Hold),
        toml::Value::Array(items) => {
            let Task::Waypoints { points } = task else {
                return Err(ctx.err(
                    v.span(),
                    format!("{expected}; a list of orientations needs type = \"waypoints\""),
                ));
            };
            let number = |x: &toml::Value| match x {
                toml::Value::Float(f) => Some(*f),
                toml::Value::Integer(i) => Some(*i as f64),
                _ => None,
            };
            let rpys: Option<Vec<[f64; 3]>> = items
                .iter()
                .map(|item| {
                    let a = item.as_array()?;
                    let n: Option<Vec<f64>> = a.iter().map(number).collect();
                    match n?.as_slice() {
                        &[r, p, y]
                            if [r, p, y].iter().all(|x| x.is_finite() && x.abs() <= 100.0) =>
                        {
                            Some([r, p, y])
                        }
                        _ => None,
                    }
                })
                .collect();
            match rpys {
                Some(rpys) if rpys.len() == points.len() => Ok(Orientation::Waypoints(
                    points
                        .iter()
                        .zip(rpys)
                        .map(|(p, [r, pi, y])| (p.0, UnitQuaternion::from_euler_angles(r, pi, y)))
                        .collect(),
                )),
                Some(rpys) => Err(ctx.err(
                    v.span(),
                    format!(
                        "{expected}: got {} orientations for {} waypoints",
                        rpys.len(),
                        points.len()
                    ),
                )),
                None => Err(ctx.err(
                    v.span(),
                    format!(
                        "{expected}; each entry is [roll, pitch, yaw] of finite numbers (|x| ≤ 100)"
                    ),
                )),
            }
        }
        other => Err(ctx.err(v.span(), format!("{expected}; got {other}"))),
    }
}

pub(super) fn build_controller(
    ctx: &Ctx,
    raw: &RawWorld,
    robot: &Robot,
    q0: &[f64],
) -> Result<ControllerSpec, WorldError> {
    let mut spec = ControllerSpec::for_robot(robot);
    let Some(c) = &raw.controller else {
        return Ok(spec);
    };
    let mut params = spec.params;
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
    if let Some(s) = &c.activation {
        params.activation = s
            .get_ref()
            .parse()
            .map_err(|e: String| ctx.err(s.span(), e))?;
    }
    if let Some(v) = &c.damper_gain {
        params.damper_gain = ctx.positive(v, "damper_gain")?;
    }
    if let Some(v) = &c.influence_distance {
        params.influence_distance = Some(ctx.positive(v, "influence_distance")?);
    }
    if let Some(v) = &c.stop_distance {
        params.stop_distance = Some(ctx.non_negative(v, "stop_distance")?);
    }
    // d_s must lie below the distance at which the rows switch on.
    for (scheme, what) in [
        (Scheme::Inequality, "safety_margin"),
        (Scheme::Damper, "influence_distance"),
    ] {
        let (ds, da) = (
            params.stop_distance_for(scheme),
            params.activation_distance(scheme),
        );
        if ds >= da {
            let span = c.stop_distance.as_ref().map_or(ctx.whole(), |v| v.span());
            return Err(ctx.err(
                span,
                format!("stop_distance = {ds} m must be below {what} = {da} m"),
            ));
        }
    }
    spec.params = params;
    if let Some(v) = &c.max_task_speed {
        spec.max_task_speed = ctx.positive(v, "max_task_speed")?;
    }
    if let Some(v) = &c.max_task_angular_speed {
        spec.max_task_angular_speed = ctx.positive(v, "max_task_angular_speed [rad/s]")?;
    }
    if let Some(v) = &c.max_joint_acceleration {
        spec.max_joint_acceleration = Some(joint_accelerations(ctx, v, robot, q0)?);
    }
    if let Some(v) = c.polish {
        spec.polish = v;
    }
    if let Some(v) = c.momentum {
        spec.momentum = v;
    }
    if let Some(v) = c.self_collision {
        spec.self_collision = v;
    }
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

/// `max_joint_acceleration`: one positive number per movable joint, or "auto" (from the
/// URDF efforts and the arm's inertia at its initial joint positions).
fn joint_accelerations(
    ctx: &Ctx,
    v: &S<toml::Value>,
    robot: &Robot,
    q0: &[f64],
) -> Result<Vec<f64>, WorldError> {
    let n = robot.dof();
    let expected = format!(
        "max_joint_acceleration must be \"auto\" or {n} numbers > 0 [rad/s² or m/s²], one per movable joint"
    );
    match v.get_ref() {
        toml::Value::String(s) if s == "auto" => Ok(robot.deliverable_acceleration(q0)),
        toml::Value::Array(items) => {
            let values: Option<Vec<f64>> = items
                .iter()
                .map(|x| match x {
                    toml::Value::Float(f) => Some(*f),
                    toml::Value::Integer(i) => Some(*i as f64),
                    _ => None,
                })
                .collect();
            match values {
                Some(a) if a.len() == n && a.iter().all(|x| x.is_finite() && *x > 0.0) => Ok(a),
                _ => Err(ctx.err(v.span(), format!("{expected}; got {}", v.get_ref()))),
            }
        }
        other => Err(ctx.err(v.span(), format!("{expected}; got {other}"))),
    }
}

/// The `[sim]` sensing keys: latency_steps (0–1000), distance_noise [m] and
/// velocity_noise [m/s] (≥ 0), noise_seed (≥ 0).
pub(super) fn build_sensing(ctx: &Ctx, raw: &RawWorld) -> Result<Sensing, WorldError> {
    let mut out = Sensing::default();
    let Some(s) = &raw.sim else {
        return Ok(out);
    };
    let s = s.get_ref();
    if let Some(v) = &s.latency_steps {
        let k = *v.get_ref();
        if !(0..=1000).contains(&k) {
            return Err(ctx.err(
                v.span(),
                format!(
                    "latency_steps = {k}; expected a whole number of control steps from 0 to 1000"
                ),
            ));
        }
        out.latency_steps = k as usize;
    }
    if let Some(v) = &s.distance_noise {
        out.distance_noise = ctx.non_negative(v, "distance_noise [m]")?;
    }
    if let Some(v) = &s.velocity_noise {
        out.velocity_noise = ctx.non_negative(v, "velocity_noise [m/s]")?;
    }
    if let Some(v) = &s.noise_seed {
        let k = *v.get_ref();
        out.seed = u64::try_from(k).map_err(|_| {
            ctx.err(
                v.span(),
                format!("noise_seed = {k}; expected a whole number ≥ 0"),
            )
        })?;
    }
    Ok(out)
}

pub(super) fn build_sim(ctx: &Ctx, raw: &RawWorld, task: &Task) -> Result<SimSpec, WorldError> {
    let mut sim = SimSpec::for_duration(task.duration());
    if let Some(s) = &raw.sim {
        let s = s.get_ref();
        if let Some(v) = &s.engine {
            sim.engine = EngineKind::parse_available(v.get_ref())
                .map_err(|e: String| ctx.err(v.span(), e))?;
        }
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
            let g = sim.gravity.norm();
            if g > MAX_GRAVITY {
                return Err(ctx.err(
                    v.span(),
                    format!("gravity of {g} m/s² is beyond any planet's; expected at most {MAX_GRAVITY} m/s²"),
                ));
            }
        }
        if let Some(v) = &s.duration {
            sim.duration = ctx.positive(v, "duration")?;
        }
    }
    let steps = (sim.duration / sim.dt).round();
    if !(1.0..=MAX_STEPS as f64).contains(&steps) {
        let span = raw
            .sim
            .as_ref()
            .and_then(|s| s.get_ref().duration.as_ref().map(|v| v.span()))
            .unwrap_or_else(|| raw.task.span());
        return Err(ctx.err(
            span,
            format!(
                "duration {} s at dt {} s is {steps} steps; expected 1 to {MAX_STEPS}",
                sim.duration, sim.dt
            ),
        ));
    }
    Ok(sim)
}

/// Largest gravity a world may have [m/s²] (Jupiter's is 24.8).
const MAX_GRAVITY: f64 = 100.0;
/// Most steps a run may take: a bound on its time and on the size of its trace.
pub(crate) const MAX_STEPS: usize = 1_000_000;

/// The judging keys: `[task] tolerance` [m] and `orientation_tolerance` [rad] (> 0),
/// `[judge] engaged_distance` [m] (≥ 0).
pub(super) fn build_judge(ctx: &Ctx, raw: &RawWorld) -> Result<Judge, WorldError> {
    let mut out = Judge::default();
    let t = raw.task.get_ref();
    if let Some(v) = &t.tolerance {
        out.tolerance = ctx.positive(v, "task.tolerance [m]")?;
    }
    if let Some(v) = &t.orientation_tolerance {
        out.orientation_tolerance = ctx.positive(v, "task.orientation_tolerance [rad]")?;
    }
    if let Some(j) = &raw.judge
        && let Some(v) = &j.engaged_distance
    {
        out.engaged_distance = Some(ctx.non_negative(v, "judge.engaged_distance [m]")?);
    }
    Ok(out)
}
