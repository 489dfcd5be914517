//! The `[[obstacle]]` and `[[environment]]` tables: shape (a mesh file read here),
//! orientation, body and motion.

use super::WorldError;
use super::ctx::Ctx;
use super::raw::{Numbers, RawEnvironment, RawMotion, RawObstacle, RawShape, S};
use super::start::{
    ObstacleValue, body_problem, obstacle_name_problem, position_problem, shape_problem,
};
use crate::physics::{Body, Obstacle, ObstacleShape};
use crate::trajectory::Motion;
use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};
use std::ops::Range;
use std::path::Path;

/// Largest magnitude of an orientation angle \[rad\], as for the task's orientations.
const MAX_ANGLE: f64 = 100.0;

/// `orientation = [roll, pitch, yaw]` \[rad\] (URDF's fixed-axis rpy), identity when
/// absent.
fn build_orientation(
    ctx: &Ctx,
    v: &Option<S<Numbers<3>>>,
) -> Result<UnitQuaternion<f64>, WorldError> {
    let Some(v) = v else {
        return Ok(UnitQuaternion::identity());
    };
    let [r, p, y] = v.get_ref().0;
    if ![r, p, y]
        .iter()
        .all(|a| a.is_finite() && a.abs() <= MAX_ANGLE)
    {
        return Err(ctx.err(
            v.span(),
            format!("orientation must be [roll, pitch, yaw] in rad, each finite and within ±{MAX_ANGLE}, got [{r}, {p}, {y}]"),
        ));
    }
    Ok(UnitQuaternion::from_euler_angles(r, p, y))
}

/// A `mesh` shape: the file (relative to the world file's folder `dir`) read and scaled,
/// kept as its convex hull's vertices.
fn build_mesh(
    ctx: &Ctx,
    dir: &Path,
    s: &RawShape,
    span: Range<usize>,
) -> Result<ObstacleShape, WorldError> {
    let file = ctx.required(&s.file, span, "file", "a mesh shape")?;
    let scale = match &s.scale {
        Some(v) => {
            let a = ctx.finite3(v, "scale")?;
            if a.min() <= 0.0 {
                return Err(ctx.err(
                    v.span(),
                    format!(
                        "scale must be three numbers > 0, got [{}, {}, {}]",
                        a.x, a.y, a.z
                    ),
                ));
            }
            a
        }
        None => Vector3::repeat(1.0),
    };
    let path = dir.join(file.get_ref());
    if !path.is_file() {
        return Err(ctx.err(
            file.span(),
            format!(
                "no mesh file at {} (file = '{}' is relative to the world file's folder)",
                path.display(),
                file.get_ref()
            ),
        ));
    }
    let (vertices, _) = crate::robot::read_mesh(&path, scale)
        .map_err(|e| ctx.err(file.span(), format!("mesh {}: {e}", path.display())))?;
    let Some(hull) = crate::physics::mesh_hull(&vertices) else {
        return Err(ctx.err(
            file.span(),
            format!("mesh {}: its vertices span no volume", path.display()),
        ));
    };
    let source = file
        .get_ref()
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or(file.get_ref());
    Ok(ObstacleShape::Mesh {
        vertices: hull.into(),
        source: source.into(),
    })
}

fn build_shape(ctx: &Ctx, dir: &Path, s: &S<RawShape>) -> Result<ObstacleShape, WorldError> {
    let span = s.span();
    let s = s.get_ref();
    let kind = s.kind.get_ref().as_str();
    let allowed: &[&str] = match kind {
        "ball" => &["radius"],
        "cuboid" => &["half_extents"],
        "capsule" => &["half_height", "radius"],
        "point" => &[],
        "mesh" => &["file", "scale"],
        _ => {
            return Err(ctx.err(
                s.kind.span(),
                format!(
                    "unknown shape type '{kind}'; expected one of: ball, cuboid, capsule, point, mesh"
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
            ("file", s.file.as_ref().map(|v| v.span())),
            ("scale", s.scale.as_ref().map(|v| v.span())),
        ],
    )?;
    if kind == "mesh" {
        return build_mesh(ctx, dir, s, span);
    }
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

/// One `[[environment]]` table: a fixed body of the scene, collided with and avoided as
/// an obstacle is and reported apart.
pub(super) fn build_environment(
    ctx: &Ctx,
    dir: &Path,
    e: &S<RawEnvironment>,
) -> Result<Obstacle, WorldError> {
    let e = e.get_ref();
    if let Some(why) = obstacle_name_problem(e.name.get_ref()) {
        return Err(ctx.err(
            e.name.span(),
            why.replace("obstacle name", "environment name"),
        ));
    }
    let shape = build_shape(ctx, dir, &e.shape)?;
    let position = Point3::from(e.position.get_ref().0);
    if let Some((_, why)) = position_problem(&position) {
        return Err(ctx.err(e.position.span(), why));
    }
    Ok(Obstacle {
        orientation: build_orientation(ctx, &e.orientation)?,
        ..Obstacle::new(e.name.get_ref().clone(), shape, position, Body::Fixed)
    })
}

pub(super) fn build_obstacle(
    ctx: &Ctx,
    dir: &Path,
    o: &S<RawObstacle>,
) -> Result<Obstacle, WorldError> {
    let span = o.span();
    let o = o.get_ref();
    if let Some(why) = obstacle_name_problem(o.name.get_ref()) {
        return Err(ctx.err(o.name.span(), why));
    }
    let shape = build_shape(ctx, dir, &o.shape)?;
    let orientation = build_orientation(ctx, &o.orientation)?;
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
        orientation,
        ..Obstacle::new(o.name.get_ref().clone(), shape, position, body)
    })
}
