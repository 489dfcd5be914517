//! The MJCF text of a scene for the MuJoCo engine: the arm as nested bodies on hinge and
//! slide joints with effort-limited motors, each obstacle a mocap body (fixed, kinematic)
//! or a free body (dynamic), every collision shape the one the judge measures on
//! ([`SceneShapes`]: primitives as MuJoCo primitives, hulls as meshes MuJoCo hulls again).

use super::convert::from_vec;
use super::{Body, Obstacle, SceneShapes, SimSpec};
use crate::robot::{JointKind, Robot};
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::parry::shape::SharedShape;
use std::fmt::Write as _;

/// Collision bits: arm geoms (type 1, affinity 2) touch obstacles (type 3, affinity 3),
/// obstacles touch each other, the arm never touches itself (self-collision is judged
/// on the distances).
const ARM_BITS: &str = r#"contype="1" conaffinity="2""#;
const OBSTACLE_BITS: &str = r#"contype="3" conaffinity="3""#;

/// Geom name of link `i`'s shape `s`, and of obstacle `j`'s shape.
pub(super) fn link_geom(i: usize, s: usize) -> String {
    format!("l{i}s{s}")
}
pub(super) fn obstacle_geom(j: usize) -> String {
    format!("o{j}")
}
/// Body names.
pub(super) fn link_body(i: usize) -> String {
    format!("link{i}")
}
pub(super) fn obstacle_body(j: usize) -> String {
    format!("obstacle{j}")
}
/// Joint and actuator name of movable joint `k` (joint-vector order).
pub(super) fn joint_name(k: usize) -> String {
    format!("q{k}")
}

fn v3(v: &Vector3<f64>) -> String {
    format!("{:e} {:e} {:e}", v.x, v.y, v.z)
}

/// `pos="…" quat="…"` of a pose (MuJoCo's quaternion order: w x y z).
fn placed(p: &Isometry3<f64>) -> String {
    let q = p.rotation.quaternion();
    format!(
        r#"pos="{}" quat="{:e} {:e} {:e} {:e}""#,
        v3(&p.translation.vector),
        q.w,
        q.i,
        q.j,
        q.k
    )
}

/// A `<geom>` of `shape` placed at `local` in its body, with `extra` attributes; a hull
/// adds its `<mesh>` to `assets`.
fn geom(
    name: &str,
    shape: &SharedShape,
    local: &Isometry3<f64>,
    extra: &str,
    assets: &mut String,
) -> String {
    let at = |p: Vector3<f64>| local * Point3::from(p);
    if let Some(b) = shape.as_ball() {
        format!(
            r#"<geom name="{name}" type="sphere" size="{:e}" {} {extra}/>"#,
            b.radius,
            placed(local)
        )
    } else if let Some(c) = shape.as_cuboid() {
        format!(
            r#"<geom name="{name}" type="box" size="{}" {} {extra}/>"#,
            v3(&from_vec(c.half_extents)),
            placed(local)
        )
    } else if let Some(c) = shape.as_capsule() {
        let (a, b) = (at(from_vec(c.segment.a)), at(from_vec(c.segment.b)));
        // A capsule of length 0 (which the loaders accept) is a ball; MuJoCo refuses a
        // `fromto` whose two points meet.
        if (b - a).norm() < 1e-9 {
            return format!(
                r#"<geom name="{name}" type="sphere" size="{:e}" pos="{}" {extra}/>"#,
                c.radius,
                v3(&a.coords)
            );
        }
        format!(
            r#"<geom name="{name}" type="capsule" size="{:e}" fromto="{} {}" {extra}/>"#,
            c.radius,
            v3(&a.coords),
            v3(&b.coords)
        )
    } else if let Some(c) = shape.as_cylinder() {
        // parry's cylinders stand on their y axis (the loaders give them length > 0).
        let h = Vector3::y() * c.half_height;
        let (a, b) = (at(-h), at(h));
        format!(
            r#"<geom name="{name}" type="cylinder" size="{:e}" fromto="{} {}" {extra}/>"#,
            c.radius,
            v3(&a.coords),
            v3(&b.coords)
        )
    } else if let Some(h) = shape.as_convex_polyhedron() {
        let mut vertex = String::new();
        for p in h.points() {
            let _ = write!(vertex, "{:e} {:e} {:e} ", p.x, p.y, p.z);
        }
        let _ = writeln!(
            assets,
            r#"    <mesh name="{name}" vertex="{}"/>"#,
            vertex.trim_end()
        );
        format!(
            r#"<geom name="{name}" type="mesh" mesh="{name}" {} {extra}/>"#,
            placed(local)
        )
    } else {
        unreachable!("scene shapes are balls, boxes, capsules, cylinders and hulls")
    }
}

/// The MJCF of `robot` (its chain from the fixed base, motors whose torque limits are
/// the URDF efforts) and `obstacles` on `shapes`, stepped at `spec`'s dt under
/// its gravity. Joints have no range: as in the Rapier engine, only the controller's
/// rate bounds keep them inside their limits, so the judge sees a joint pushed past one.
pub(super) fn mjcf(
    robot: &Robot,
    obstacles: &[Obstacle],
    shapes: &SceneShapes,
    spec: &SimSpec,
) -> String {
    let mut assets = String::new();
    let mut world = String::new();
    let mut actuators = String::new();
    let mut k = 0;
    let mut depth = 0;
    for (i, link) in robot.links.iter().enumerate() {
        let pad = "  ".repeat(depth + 2);
        let origin = match i {
            0 => Isometry3::identity(),
            _ => robot.joints()[i - 1].origin,
        };
        let _ = writeln!(
            world,
            r#"{pad}<body name="{}" {}>"#,
            link_body(i),
            placed(&origin)
        );
        if i > 0 {
            let j = &robot.joints()[i - 1];
            if j.kind.is_movable() {
                let kind = match j.kind {
                    JointKind::Prismatic => "slide",
                    _ => "hinge",
                };
                let _ = writeln!(
                    world,
                    r#"{pad}  <joint name="{}" type="{kind}" axis="{}" damping="0" armature="0" limited="false"/>"#,
                    joint_name(k),
                    v3(&j.axis.into_inner())
                );
                // A torque (force) motor; the engine turns the rate command into its
                // torque each step, clamped at the URDF effort (MujocoEngine::advance).
                let _ = writeln!(
                    actuators,
                    r#"    <motor name="{}" joint="{}" gear="1"/>"#,
                    joint_name(k),
                    joint_name(k)
                );
                k += 1;
            }
        }
        let (m, inertia, com) = super::mass::simulated(&link.inertial);
        let _ = writeln!(
            world,
            r#"{pad}  <inertial pos="{}" mass="{m:e}" fullinertia="{:e} {:e} {:e} {:e} {:e} {:e}"/>"#,
            v3(&com.coords),
            inertia[(0, 0)],
            inertia[(1, 1)],
            inertia[(2, 2)],
            inertia[(0, 1)],
            inertia[(0, 2)],
            inertia[(1, 2)]
        );
        for (s, placed_shape) in shapes.links[i].iter().enumerate() {
            let g = geom(
                &link_geom(i, s),
                &placed_shape.shape,
                &placed_shape.local,
                &format!(r#"{ARM_BITS} friction="0.5 0.005 0.0001""#),
                &mut assets,
            );
            let _ = writeln!(world, "{pad}  {g}");
        }
        depth += 1;
    }
    for d in (0..depth).rev() {
        let _ = writeln!(world, "{}</body>", "  ".repeat(d + 2));
    }
    for (j, o) in obstacles.iter().enumerate() {
        let pose = o.start_pose();
        let shape = &shapes.obstacles[j].shape;
        let (head, extra) = match &o.body {
            Body::Fixed | Body::Kinematic(_) => (
                r#"mocap="true""#.to_string(),
                format!(r#"{OBSTACLE_BITS} friction="0.5 0.005 0.0001""#),
            ),
            Body::Dynamic { mass, .. } => (
                String::new(),
                format!(r#"{OBSTACLE_BITS} friction="0.5 0.005 0.0001" mass="{mass:e}""#),
            ),
        };
        let _ = writeln!(
            world,
            r#"    <body name="{}" {} {head}>"#,
            obstacle_body(j),
            placed(&pose)
        );
        if matches!(o.body, Body::Dynamic { .. }) {
            let _ = writeln!(world, r#"      <freejoint name="{}"/>"#, obstacle_body(j));
        }
        let g = geom(
            &obstacle_geom(j),
            shape,
            &Isometry3::identity(),
            &extra,
            &mut assets,
        );
        let _ = writeln!(world, "      {g}");
        let _ = writeln!(world, "    </body>");
    }
    format!(
        r#"<mujoco model="{name}">
  <compiler angle="radian" autolimits="false" inertiafromgeom="auto" balanceinertia="true"/>
  <option timestep="{dt:e}" gravity="{gravity}" integrator="Euler"/>
  <asset>
{assets}  </asset>
  <worldbody>
{world}  </worldbody>
  <actuator>
{actuators}  </actuator>
</mujoco>
"#,
        name = robot.name.replace(['"', '<', '>', '&'], "_"),
        dt = spec.dt,
        gravity = v3(&spec.gravity),
    )
}
