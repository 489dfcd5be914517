//! A serial chain from an MJCF file (feature `mujoco`), read through MuJoCo's own
//! compiler (includes, defaults, classes and mesh files resolved as MuJoCo resolves
//! them): bodies from a base to a tip on hinge and slide joints, their inertias, ranges
//! and collision geoms (primitives; meshes as their vertices, collided with as hulls).
//! MJCF has no joint velocity limit, so the caller gives them; a joint's effort is the
//! force range of the actuator that drives it.

use super::{
    Geometry, Inertial, Joint, JointKind, JointLimits, Link, LinkShape, Robot, RobotError,
};
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::{
    Isometry3, Matrix3, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// MuJoCo's joint types (mjtJoint) and geom types (mjtGeom) by number.
const JOINT_SLIDE: i32 = 2;
const JOINT_HINGE: i32 = 3;
const GEOM_SPHERE: i32 = 2;
const GEOM_CAPSULE: i32 = 3;
const GEOM_CYLINDER: i32 = 5;
const GEOM_BOX: i32 = 6;
const GEOM_MESH: i32 = 7;
/// mjtTrn: an actuator that drives a joint.
const TRN_JOINT: i32 = 0;

fn pose(p: &[f64; 3], q: &[f64; 4]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
    )
}

/// How to read an MJCF: the chain's ends and the joints' velocity limits.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MjcfOptions {
    /// Base body (default: the first body under the world).
    pub base: Option<String>,
    /// Tip body (default: the single leaf below the base).
    pub tip: Option<String>,
    /// One velocity limit a movable joint of the chain, base to tip [rad/s or m/s];
    /// `None` (for looking at the chain, as `clearance robot` does): unbounded. A world
    /// requires them.
    pub velocity_limits: Option<Vec<f64>>,
}

fn err(file: &Path, problem: String) -> RobotError {
    RobotError::Mjcf {
        file: file.to_path_buf(),
        problem,
    }
}

/// Loads the chain from the MJCF file at `path`.
pub(super) fn load_file(path: PathBuf, options: &MjcfOptions) -> Result<Robot, RobotError> {
    let file = path.as_path();
    if !file.is_file() {
        return Err(RobotError::Io {
            file: path.clone(),
            message: "no such file".into(),
        });
    }
    // MuJoCo's compiler takes URDF as well: a URDF given as MJCF is named as such.
    let text = crate::input::read_text(file, crate::input::MAX_URDF_BYTES).map_err(|e| {
        RobotError::Io {
            file: path.clone(),
            message: e.to_string(),
        }
    })?;
    match super::xml_scan::root(&text) {
        Some(("mujoco", _)) => {}
        Some((root, line)) => {
            return Err(err(
                file,
                format!(
                    "not an MJCF: the root element (line {line}) is <{root}>{}; expected <mujoco>",
                    if root == "robot" {
                        ", a URDF: give it as [robot] urdf"
                    } else {
                        ""
                    }
                ),
            ));
        }
        None => {
            return Err(err(
                file,
                "no XML element in it; expected an MJCF file whose root element is <mujoco>".into(),
            ));
        }
    }
    let m = MjModel::from_xml(file)
        .map_err(|e| err(file, format!("MuJoCo's compiler refused it: {e}")))?;
    let nbody = m.ffi().nbody as usize;
    let name = |kind, id| m.id_to_name(kind, id).unwrap_or("").to_string();
    let body_named = |wanted: &str| {
        (1..nbody)
            .find(|&b| name(MjtObjBase::mjOBJ_BODY, b) == wanted)
            .ok_or_else(|| RobotError::UnknownLink {
                file: path.clone(),
                name: wanted.to_string(),
                available: (1..nbody)
                    .map(|b| name(MjtObjBase::mjOBJ_BODY, b))
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    };
    let parent = m.body_parentid();
    let base = match &options.base {
        Some(b) => body_named(b)?,
        None => (1..nbody)
            .find(|&b| parent[b] == 0)
            .ok_or_else(|| err(file, "no body under <worldbody>; expected an arm".into()))?,
    };
    let below = |b: usize| (b + 1..nbody).filter(move |&c| parent[c] as usize == b);
    let tip = match &options.tip {
        Some(t) => body_named(t)?,
        None => {
            let mut b = base;
            loop {
                let children: Vec<usize> = below(b).collect();
                match children.len() {
                    0 => break b,
                    1 => b = children[0],
                    _ => {
                        return Err(err(
                            file,
                            format!(
                                "body '{}' branches ({}); expected a serial chain, or a tip body named in [robot] tip_link",
                                name(MjtObjBase::mjOBJ_BODY, b),
                                children
                                    .iter()
                                    .map(|&c| name(MjtObjBase::mjOBJ_BODY, c))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        ));
                    }
                }
            }
        }
    };
    // The chain, tip back to base.
    let mut chain = vec![tip];
    while *chain.last().expect("the tip") != base {
        let up = parent[*chain.last().expect("a body")] as usize;
        if up == 0 {
            return Err(err(
                file,
                format!(
                    "body '{}' is not below the base '{}'",
                    name(MjtObjBase::mjOBJ_BODY, tip),
                    name(MjtObjBase::mjOBJ_BODY, base)
                ),
            ));
        }
        chain.push(up);
    }
    chain.reverse();
    // The effort of each joint: |gear| × the force range of the actuator driving it.
    let mut effort = vec![None; m.ffi().njnt as usize];
    for a in 0..m.ffi().nactuator as usize {
        if m.actuator_trntype()[a] as i32 == TRN_JOINT && m.actuator_forcelimited()[a] {
            let j = m.actuator_trnid()[a][0] as usize;
            let r = m.actuator_forcerange()[a];
            effort[j] = Some(m.actuator_gear()[a][0].abs() * r[0].abs().max(r[1].abs()));
        }
    }
    // Link 0 is the world frame, the base hangs from it by a fixed joint at its pose:
    // an MJCF places its base anywhere (the UR5e's turned a quarter about z).
    let mut links = vec![Link {
        name: "world".into(),
        inertial: Inertial {
            mass: 0.0,
            com: Point3::origin(),
            inertia: Matrix3::zeros(),
        },
        carried: Vec::new(),
        shapes: Vec::new(),
    }];
    let mut joints = Vec::new();
    // The previous link frame, in its body's frame (a joint's anchor shifts it).
    let mut anchor_prev = Isometry3::identity();
    let mut movable = 0;
    let (jnt_body, jnt_type) = (m.jnt_bodyid(), m.jnt_type());
    for (i, &b) in chain.iter().enumerate() {
        let bname = name(MjtObjBase::mjOBJ_BODY, b);
        let own: Vec<usize> = (0..m.ffi().njnt as usize)
            .filter(|&j| jnt_body[j] as usize == b)
            .collect();
        if own.len() > 1 {
            return Err(err(
                file,
                format!(
                    "body '{bname}' has {} joints; expected one at most (a serial chain of hinge and slide joints)",
                    own.len()
                ),
            ));
        }
        let body = pose(&m.body_pos()[b], &m.body_quat()[b]);
        let (kind, anchor, axis, limits, jname) = match own.first() {
            None => (
                JointKind::Fixed,
                Isometry3::identity(),
                Vector3::z_axis(),
                None,
                format!("{bname}_fixed"),
            ),
            Some(&j) => {
                let jname = name(MjtObjBase::mjOBJ_JOINT, j);
                let kind = match jnt_type[j] as i32 {
                    JOINT_HINGE if m.jnt_limited()[j] => JointKind::Revolute,
                    JOINT_HINGE => JointKind::Continuous,
                    JOINT_SLIDE => JointKind::Prismatic,
                    _ => {
                        return Err(err(
                            file,
                            format!(
                                "joint '{jname}' is a ball or free joint; expected hinge or slide joints"
                            ),
                        ));
                    }
                };
                if i == 0 {
                    return Err(err(
                        file,
                        format!(
                            "the base body '{bname}' moves on joint '{jname}'; expected a fixed base (name a base below it)"
                        ),
                    ));
                }
                let a = m.jnt_axis()[j];
                let axis = Unit::try_new(Vector3::new(a[0], a[1], a[2]), 1e-12)
                    .ok_or_else(|| err(file, format!("joint '{jname}': its axis is zero")))?;
                let velocity = match &options.velocity_limits {
                    None => f64::INFINITY,
                    Some(v) => *v.get(movable).ok_or_else(|| {
                        err(
                            file,
                            format!(
                                "[robot] velocity_limits has {} values; expected one per movable joint (joint '{jname}' is number {})",
                                v.len(),
                                movable + 1
                            ),
                        )
                    })?,
                };
                let effort = effort[j].ok_or_else(|| {
                    err(
                        file,
                        format!("joint '{jname}': no force-limited actuator drives it; expected an actuator with forcerange on it (its effort)"),
                    )
                })?;
                let r = m.jnt_range()[j];
                let (lower, upper) = match kind {
                    JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
                    _ => (r[0], r[1]),
                };
                movable += 1;
                let p = m.jnt_pos()[j];
                (
                    kind,
                    Isometry3::translation(p[0], p[1], p[2]),
                    axis,
                    Some(JointLimits {
                        lower,
                        upper,
                        velocity,
                        effort,
                    }),
                    jname,
                )
            }
        };
        // The link frame sits at the joint's anchor in the body frame; the base at its
        // pose in the world (its ancestors' offsets composed).
        let origin = match i {
            0 => {
                let mut world = body;
                let mut up = parent[b] as usize;
                while up != 0 {
                    world = pose(&m.body_pos()[up], &m.body_quat()[up]) * world;
                    up = parent[up] as usize;
                }
                world
            }
            _ => anchor_prev.inverse() * body * anchor,
        };
        joints.push(Joint {
            name: jname,
            kind,
            origin,
            axis,
            limits,
        });
        let to_link = anchor.inverse();
        let ip = pose(&m.body_ipos()[b], &m.body_iquat()[b]);
        let d = m.body_inertia()[b];
        let rot = (to_link * ip).rotation.to_rotation_matrix();
        let inertia = rot.matrix()
            * Matrix3::from_diagonal(&Vector3::new(d[0], d[1], d[2]))
            * rot.matrix().transpose();
        let mut shapes = Vec::new();
        for g in 0..m.ffi().ngeom as usize {
            if m.geom_bodyid()[g] as usize != b
                || (m.geom_contype()[g] == 0 && m.geom_conaffinity()[g] == 0)
            {
                continue;
            }
            let s = m.geom_size()[g];
            let at = to_link * pose(&m.geom_pos()[g], &m.geom_quat()[g]);
            let geometry = match m.geom_type()[g] as i32 {
                GEOM_SPHERE => Geometry::Sphere { radius: s[0] },
                GEOM_CAPSULE => Geometry::Capsule {
                    radius: s[0],
                    half_length: s[1],
                },
                GEOM_CYLINDER => Geometry::Cylinder {
                    radius: s[0],
                    half_length: s[1],
                },
                GEOM_BOX => Geometry::Box {
                    half_extents: Vector3::new(s[0], s[1], s[2]),
                },
                GEOM_MESH => {
                    let mesh = m.geom_dataid()[g] as usize;
                    let (start, n) = (
                        m.mesh_vertadr()[mesh] as usize,
                        m.mesh_vertnum()[mesh] as usize,
                    );
                    let vertices: Vec<Point3<f64>> = m.mesh_vert()[start..start + n]
                        .iter()
                        .map(|v| {
                            at * Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
                        })
                        .collect();
                    shapes.push(LinkShape {
                        origin: Isometry3::identity(),
                        geometry: Geometry::Mesh {
                            vertices: Arc::from(vertices),
                            triangles: Arc::from(Vec::new()),
                            source: Arc::from(name(MjtObjBase::mjOBJ_MESH, mesh)),
                        },
                    });
                    continue;
                }
                other => {
                    return Err(err(
                        file,
                        format!(
                            "body '{bname}': a collision geom of MuJoCo type {other} (a plane, height field or ellipsoid); expected spheres, capsules, cylinders, boxes or meshes"
                        ),
                    ));
                }
            };
            shapes.push(LinkShape {
                origin: at,
                geometry,
            });
        }
        links.push(Link {
            name: bname,
            inertial: Inertial {
                mass: m.body_mass()[b],
                com: to_link * Point3::from(ip.translation.vector),
                inertia,
            },
            carried: Vec::new(),
            shapes,
        });
        anchor_prev = anchor;
    }
    if let Some(v) = &options.velocity_limits
        && v.len() != movable
    {
        return Err(err(
            file,
            format!(
                "[robot] velocity_limits has {} values; the chain has {movable} movable joints",
                v.len()
            ),
        ));
    }
    Ok(Robot::new(
        file.file_stem()
            .map_or("mjcf".into(), |s| s.to_string_lossy().into_owned()),
        path.clone(),
        links,
        joints,
    ))
}
