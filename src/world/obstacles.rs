//! The `[[obstacle]]` tables: shape, body and motion.

use super::WorldError;
use super::ctx::Ctx;
use super::raw::{RawMotion, RawObstacle, RawShape, S};
use super::start::{
    ObstacleValue, body_problem, obstacle_name_problem, position_problem, shape_problem,
};
use crate::physics::{Body, Obstacle, ObstacleShape};
use crate::trajectory::Motion;
use nalgebra::{Point3, Unit, Vector3};
use std::ops::Range;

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
    let number = |v: &Option<S<f64>>, key: &str| {
        ctx.required(v, span.clone(), key, &what)
            .map(|v| *v.get_ref())
    };
    let shape = match kind {
        "ball" => ObstacleShape::Ball {
            radius: number(&s.radius, "radius")?,
        },
        "cuboid" => ObstacleShape::Cuboid {
            half_extents: Vector3::from(
                ctx.required(&s.half_extents, span.clone(), "half_extents", &what)?
                    .get_ref()
                    .0,
            ),
        },
        "capsule" => ObstacleShape::Capsule {
            half_height: number(&s.half_height, "half_height")?,
            radius: number(&s.radius, "radius")?,
        },
        _ => ObstacleShape::Point,
    };
    match shape_problem(&shape) {
        None => Ok(shape),
        Some((value, why)) => {
            let at = match value {
                ObstacleValue::HalfExtents => s.half_extents.as_ref().map(|v| v.span()),
                ObstacleValue::HalfHeight => s.half_height.as_ref().map(|v| v.span()),
                _ => s.radius.as_ref().map(|v| v.span()),
            };
            Err(ctx.err(at.unwrap_or(span), why))
        }
    }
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
                    "unknown motion type '{kind}'; expected one of: linear, circle, sine, waypoints{}",
                    if ["crossing", "orbit", "oscillation", "thrown"].contains(&kind) {
                        " (crossing, orbit, oscillation and thrown are [stress] motions, drawn by `clearance stress`)"
                    } else {
                        ""
                    }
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
            Motion::orbit(center, radius, period, axis, p0)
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

pub(super) fn build_obstacle(ctx: &Ctx, o: &S<RawObstacle>) -> Result<Obstacle, WorldError> {
    let span = o.span();
    let o = o.get_ref();
    if let Some(why) = obstacle_name_problem(o.name.get_ref()) {
        return Err(ctx.err(o.name.span(), why));
    }
    let shape = build_shape(ctx, &o.shape)?;
    let position = Point3::from(o.position.get_ref().0);
    if let Some((_, why)) = position_problem(&position) {
        return Err(ctx.err(o.position.span(), why));
    }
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
            let mass = ctx.required(&o.mass, span, "mass", "a dynamic obstacle")?;
            let velocity = o.velocity.as_ref();
            let body = Body::Dynamic {
                mass: *mass.get_ref(),
                velocity: velocity.map_or(Vector3::zeros(), |v| Vector3::from(v.get_ref().0)),
            };
            if let Some((value, why)) = body_problem(&body) {
                let at = match (value, velocity) {
                    (ObstacleValue::Velocity, Some(v)) => v.span(),
                    _ => mass.span(),
                };
                return Err(ctx.err(at, why));
            }
            body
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
