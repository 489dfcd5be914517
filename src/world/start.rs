//! The checks a world passes before it runs, shared by the loader and worlds built in
//! code: plain names, joints within their limits, nothing inside the arm at the start.
//! Each returns what is wrong, for the caller to place (a span, or the world's name).

use super::ctx::{finite3_problem, is_plain_name, non_negative_problem, positive_problem};
use crate::control::FAR;
use crate::physics::{
    Body, Obstacle, ObstacleShape, SceneShapes, link_shape, measure_self, obstacle_shape,
    proximity, self_touches_of,
};
use crate::robot::{Frames, Robot};
use nalgebra::Point3;

/// Why `name` cannot name a world (it names the output folder).
pub(super) fn world_name_problem(name: &str) -> Option<String> {
    (!is_plain_name(name)).then(|| {
        format!(
            "name '{}' names the output folder; expected 1 to 64 letters, digits, '_', '-' or '.' (not first)",
            name.escape_debug()
        )
    })
}

/// Why `name` cannot name an obstacle (it becomes a trace.csv column).
pub(super) fn obstacle_name_problem(name: &str) -> Option<String> {
    (!is_plain_name(name)).then(|| {
        format!(
            "obstacle name '{}' becomes a trace.csv column; expected 1 to 64 letters, digits, '_', '-' or '.' (not first)",
            name.escape_debug()
        )
    })
}

/// Why `name` cannot name another obstacle: one of `earlier` has it already.
pub(super) fn obstacle_name_taken(earlier: &[Obstacle], name: &str) -> Option<String> {
    earlier
        .iter()
        .any(|o| o.name == name)
        .then(|| format!("obstacle name '{name}' is used twice"))
}

/// Which number of an obstacle a problem is about (the loader points at its key).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ObstacleValue {
    /// A ball's or capsule's radius.
    Radius,
    /// A cuboid's half extents.
    HalfExtents,
    /// A capsule's half height.
    HalfHeight,
    /// Where it starts.
    Position,
    /// A dynamic body's mass.
    Mass,
    /// A dynamic body's initial velocity.
    Velocity,
    /// A mesh shape's vertices.
    Mesh,
}

/// Why `shape`'s sizes cannot be: each finite, > 0 and at most 1e6 (a capsule's half
/// height may be 0, a ball), with the value it is about.
pub(super) fn shape_problem(shape: &ObstacleShape) -> Option<(ObstacleValue, String)> {
    use ObstacleValue as V;
    match *shape {
        ObstacleShape::Ball { radius } => {
            positive_problem(radius, "radius").map(|why| (V::Radius, why))
        }
        ObstacleShape::Cuboid { half_extents } => {
            let h = [half_extents.x, half_extents.y, half_extents.z];
            finite3_problem(h, "half_extents")
                .or_else(|| {
                    (half_extents.min() <= 0.0).then(|| "half_extents must all be > 0".into())
                })
                .map(|why| (V::HalfExtents, why))
        }
        ObstacleShape::Capsule {
            half_height,
            radius,
        } => non_negative_problem(half_height, "half_height")
            .map(|why| (V::HalfHeight, why))
            .or_else(|| positive_problem(radius, "radius").map(|why| (V::Radius, why))),
        ObstacleShape::Point => None,
        // The loader's mesh reader checked every vertex and that they span a volume.
        ObstacleShape::Mesh { ref vertices, .. } => vertices
            .iter()
            .find_map(|v| finite3_problem([v.x, v.y, v.z], "a mesh vertex"))
            .or_else(|| {
                crate::physics::mesh_hull(vertices).is_none().then(|| {
                    "a mesh shape's vertices must span a volume (at least four not in a plane)"
                        .into()
                })
            })
            .map(|why| (V::Mesh, why)),
    }
}

/// Why an obstacle cannot start at `position`: not three finite numbers of at most 1e6.
pub(super) fn position_problem(position: &Point3<f64>) -> Option<(ObstacleValue, String)> {
    let p = [position.x, position.y, position.z];
    finite3_problem(p, "position").map(|why| (ObstacleValue::Position, why))
}

/// Why `body` cannot be: a dynamic body's mass not finite and > 0, or its velocity not
/// finite (each at most 1e6). A motion's numbers are the loader's to check (in code, a
/// non-finite one stops the run as diverged).
pub(super) fn body_problem(body: &Body) -> Option<(ObstacleValue, String)> {
    match body {
        Body::Dynamic { mass, velocity } => positive_problem(*mass, "mass")
            .map(|why| (ObstacleValue::Mass, why))
            .or_else(|| {
                finite3_problem([velocity.x, velocity.y, velocity.z], "velocity")
                    .map(|why| (ObstacleValue::Velocity, why))
            }),
        Body::Fixed | Body::Kinematic(_) => None,
    }
}

/// Why `o`'s numbers cannot be ([`shape_problem`], [`position_problem`],
/// [`body_problem`], in that order): the one set of rules for obstacles from a world file
/// and obstacles built in code.
pub(super) fn obstacle_values_problem(o: &Obstacle) -> Option<(ObstacleValue, String)> {
    shape_problem(&o.shape)
        .or_else(|| position_problem(&o.position))
        .or_else(|| body_problem(&o.body))
}

/// Why `q0` cannot start `robot`: not one value per movable joint, or one outside its
/// limits.
pub(super) fn joints_problem(robot: &Robot, q0: &[f64]) -> Option<String> {
    if q0.len() != robot.dof() {
        return Some(format!(
            "initial_joints has {} values but the URDF chain has {} movable joints ({})",
            q0.len(),
            robot.dof(),
            robot
                .movable_joints()
                .map(|j| j.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    q0.iter()
        .zip(robot.movable_joints().zip(robot.limits()))
        .find(|(v, (_, l))| !v.is_finite() || **v < l.lower || **v > l.upper)
        .map(|(v, (j, l))| {
            format!(
                "initial value {v} of joint '{}' is outside its limits [{}, {}]",
                j.name, l.lower, l.upper
            )
        })
}

/// Why the arm cannot start at `frames`: two of its links touch.
pub(super) fn self_touch_problem(robot: &Robot, frames: &Frames) -> Option<String> {
    let shapes = SceneShapes::new(robot, &[]);
    let start = measure_self(&shapes.links, &frames.links, &shapes.self_pairs, 0.0);
    self_touches_of(&start).first().map(|t| {
        format!(
            "the initial joints put link '{}' inside link '{}' (penetration {:.4} m); choose a pose where the arm does not touch itself",
            robot.links[t.link].name, robot.links[t.other].name, t.depth
        )
    })
}

/// Why `o` cannot start where it does: inside a link of the arm posed by `frames`.
pub(super) fn obstacle_inside_problem(
    robot: &Robot,
    frames: &Frames,
    o: &Obstacle,
) -> Option<String> {
    obstacle_inside_problem_but(robot, frames, o, &|_| false)
}

/// As [`obstacle_inside_problem`], the links for which `skip` holds left out (pairs the
/// world's `[judge] ignore` leaves out).
pub(super) fn obstacle_inside_problem_but(
    robot: &Robot,
    frames: &Frames,
    o: &Obstacle,
    skip: &dyn Fn(usize) -> bool,
) -> Option<String> {
    let (d, li) = clearance_but(robot, frames, o, skip)?;
    (d <= 0.0).then(|| {
        format!(
            "obstacle '{}' starts inside link '{}' (penetration {:.4} m); move it out of the arm",
            o.name, robot.links[li].name, -d
        )
    })
}

/// Smallest signed distance [m] from obstacle `o` (where it starts) to the arm's link
/// shapes posed by `frames`, with the link index; None for an arm without shapes.
pub(super) fn clearance(robot: &Robot, frames: &Frames, o: &Obstacle) -> Option<(f64, usize)> {
    clearance_but(robot, frames, o, &|_| false)
}

/// As [`clearance`], over the links for which `skip` does not hold.
fn clearance_but(
    robot: &Robot,
    frames: &Frames,
    o: &Obstacle,
    skip: &dyn Fn(usize) -> bool,
) -> Option<(f64, usize)> {
    let shape = obstacle_shape(&o.shape);
    let pose = o.start_pose();
    let mut best: Option<(f64, usize)> = None;
    for (li, link) in robot.links.iter().enumerate().filter(|(li, _)| !skip(*li)) {
        for s in &link.shapes {
            let (ls, local) = link_shape(&s.geometry);
            let lp = frames.links[li] * s.origin * local;
            if let Some(p) = proximity(&lp, &ls, &pose, &shape, FAR)
                && best.is_none_or(|b| p.distance < b.0)
            {
                best = Some((p.distance, li));
            }
        }
    }
    best
}
