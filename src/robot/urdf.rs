//! URDF → [`Robot`]: picks the serial chain from a base to a tip link and checks
//! everything the controller and the simulator rely on.

use super::{
    Geometry, Inertial, Joint, JointKind, JointLimits, Link, LinkShape, Robot, RobotError,
};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::PathBuf;

pub(super) fn load_file(
    file: PathBuf,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<Robot, RobotError> {
    let text = std::fs::read_to_string(&file).map_err(|e| RobotError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    load_str(&text, file, base, tip)
}

pub(super) fn load_str(
    text: &str,
    file: PathBuf,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<Robot, RobotError> {
    let urdf = urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse {
        file: file.clone(),
        message: e.to_string(),
    })?;
    Loader { file, urdf: &urdf }.chain(base, tip)
}

struct Loader<'a> {
    file: PathBuf,
    urdf: &'a urdf_rs::Robot,
}

/// URDF `<origin xyz rpy>`: rpy are fixed-axis roll (x), pitch (y), yaw (z).
fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

impl Loader<'_> {
    fn link_names(&self) -> String {
        self.urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn chain(&self, base: Option<&str>, tip: Option<&str>) -> Result<Robot, RobotError> {
        let file = &self.file;
        let links: HashMap<&str, &urdf_rs::Link> = self
            .urdf
            .links
            .iter()
            .map(|l| (l.name.as_str(), l))
            .collect();
        // parent joint of each child link, and children of each link
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &self.urdf.joints {
            for name in [&j.parent.link, &j.child.link] {
                if !links.contains_key(name.as_str()) {
                    return Err(RobotError::DanglingJoint {
                        file: file.clone(),
                        joint: j.name.clone(),
                        link: name.clone(),
                    });
                }
            }
            parent_joint.insert(j.child.link.as_str(), j);
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        let check_name = |name: &str| -> Result<(), RobotError> {
            if links.contains_key(name) {
                Ok(())
            } else {
                Err(RobotError::UnknownLink {
                    file: file.clone(),
                    name: name.to_string(),
                    available: self.link_names(),
                })
            }
        };
        let base: &str = match base {
            Some(b) => {
                check_name(b)?;
                b
            }
            None => {
                let roots: Vec<&str> = self
                    .urdf
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .filter(|n| !parent_joint.contains_key(n))
                    .collect();
                if roots.len() != 1 {
                    return Err(RobotError::Roots {
                        file: file.clone(),
                        found: if roots.is_empty() {
                            "none".into()
                        } else {
                            roots.join(", ")
                        },
                    });
                }
                roots[0]
            }
        };
        let tip: &str = match tip {
            Some(t) => {
                check_name(t)?;
                t
            }
            None => {
                let mut leaves = Vec::new();
                let mut stack = vec![base];
                while let Some(l) = stack.pop() {
                    match children.get(l) {
                        Some(js) if !js.is_empty() => {
                            stack.extend(js.iter().map(|j| j.child.link.as_str()))
                        }
                        _ => leaves.push(l),
                    }
                }
                if leaves.len() != 1 {
                    leaves.sort();
                    return Err(RobotError::Branching {
                        file: file.clone(),
                        base: base.into(),
                        leaves: leaves.join(", "),
                    });
                }
                leaves[0]
            }
        };
        // walk from tip up to base
        let mut path: Vec<&urdf_rs::Joint> = Vec::new();
        let mut at = tip;
        while at != base {
            match parent_joint.get(at) {
                Some(j) if path.len() <= self.urdf.joints.len() => {
                    path.push(j);
                    at = j.parent.link.as_str();
                }
                _ => {
                    return Err(RobotError::NotBelow {
                        file: file.clone(),
                        base: base.into(),
                        tip: tip.into(),
                    });
                }
            }
        }
        path.reverse();
        let mut chain_links = vec![self.link(links[base])?];
        let mut joints = Vec::with_capacity(path.len());
        for j in path {
            joints.push(self.joint(j)?);
            chain_links.push(self.link(links[j.child.link.as_str()])?);
        }
        let robot = Robot::new(self.urdf.name.clone(), file.clone(), chain_links, joints);
        if robot.dof() == 0 {
            return Err(RobotError::NoDof {
                file: file.clone(),
                base: base.into(),
                tip: tip.into(),
            });
        }
        Ok(robot)
    }

    fn joint(&self, j: &urdf_rs::Joint) -> Result<Joint, RobotError> {
        use urdf_rs::JointType as T;
        let kind = match j.joint_type {
            T::Revolute => JointKind::Revolute,
            T::Continuous => JointKind::Continuous,
            T::Prismatic => JointKind::Prismatic,
            T::Fixed => JointKind::Fixed,
            ref other => {
                return Err(RobotError::UnsupportedJoint {
                    file: self.file.clone(),
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        let axis = Vector3::from(j.axis.xyz.0);
        let axis = if kind.is_movable() {
            if !(axis.norm() > 1e-12) || !axis.iter().all(|v| v.is_finite()) {
                return Err(RobotError::Axis {
                    file: self.file.clone(),
                    joint: j.name.clone(),
                });
            }
            Unit::new_normalize(axis)
        } else {
            Vector3::z_axis()
        };
        let limits = if kind.is_movable() {
            Some(self.limits(j, kind)?)
        } else {
            None
        };
        Ok(Joint {
            name: j.name.clone(),
            kind,
            origin: pose(&j.origin),
            axis,
            limits,
        })
    }

    fn limits(&self, j: &urdf_rs::Joint, kind: JointKind) -> Result<JointLimits, RobotError> {
        let l = &j.limit;
        let err = |problem: String| RobotError::Limit {
            file: self.file.clone(),
            joint: j.name.clone(),
            problem,
        };
        let (lower, upper) = if kind == JointKind::Continuous {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            if l.lower.is_nan() || l.upper.is_nan() || !(l.lower < l.upper) {
                return Err(err(format!(
                    "expected lower < upper, got lower = {}, upper = {}",
                    l.lower, l.upper
                )));
            }
            (l.lower, l.upper)
        };
        if !(l.velocity > 0.0) || !l.velocity.is_finite() {
            return Err(err(format!(
                "expected a finite velocity > 0, got {}",
                l.velocity
            )));
        }
        if !(l.effort > 0.0) {
            return Err(err(format!("expected effort > 0, got {}", l.effort)));
        }
        Ok(JointLimits {
            lower,
            upper,
            velocity: l.velocity,
            effort: l.effort,
        })
    }

    fn link(&self, l: &urdf_rs::Link) -> Result<Link, RobotError> {
        let i = &l.inertial;
        let frame = pose(&i.origin);
        let t = &i.inertia;
        let local = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        let r = frame.rotation.to_rotation_matrix();
        let inertial = Inertial {
            mass: i.mass.value,
            com: Point3::from(frame.translation.vector),
            inertia: r.matrix() * local * r.matrix().transpose(),
        };
        let mut shapes = Vec::new();
        for c in &l.collision {
            let bad = |shape: &str, problem: String| RobotError::BadShape {
                file: self.file.clone(),
                link: l.name.clone(),
                shape: shape.into(),
                problem,
            };
            let positive = |v: f64| v.is_finite() && v > 0.0;
            let geometry = match &c.geometry {
                urdf_rs::Geometry::Mesh { filename, .. } => {
                    return Err(RobotError::MeshCollision {
                        file: self.file.clone(),
                        link: l.name.clone(),
                        filename: filename.clone(),
                    });
                }
                urdf_rs::Geometry::Sphere { radius } => {
                    if !positive(*radius) {
                        return Err(bad("sphere", format!("radius {radius}")));
                    }
                    Geometry::Sphere { radius: *radius }
                }
                urdf_rs::Geometry::Box { size } => {
                    if !size.0.iter().all(|&v| positive(v)) {
                        return Err(bad("box", format!("size {:?}", size.0)));
                    }
                    Geometry::Box {
                        half_extents: Vector3::from(size.0) / 2.0,
                    }
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    if !positive(*radius) || !positive(*length) {
                        return Err(bad("cylinder", format!("radius {radius}, length {length}")));
                    }
                    Geometry::Cylinder {
                        radius: *radius,
                        half_length: length / 2.0,
                    }
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    if !(positive(*radius) && length.is_finite() && *length >= 0.0) {
                        return Err(bad("capsule", format!("radius {radius}, length {length}")));
                    }
                    Geometry::Capsule {
                        radius: *radius,
                        half_length: length / 2.0,
                    }
                }
            };
            shapes.push(LinkShape {
                origin: pose(&c.origin),
                geometry,
            });
        }
        Ok(Link {
            name: l.name.clone(),
            inertial,
            shapes,
        })
    }
}
