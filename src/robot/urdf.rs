//! URDF → [`Robot`]: picks the serial chain from a base to a tip link and checks
//! everything the controller and the simulator rely on.

use super::mesh::{self, MeshProblem, PackagePaths};
use super::xml_scan::{self, MAX_XML_DEPTH, XmlLimit};
use super::{
    Geometry, Inertial, Joint, JointKind, JointLimits, Link, LinkShape, Robot, RobotError,
    UrdfOptions,
};
use crate::input::{MAX_INPUT_MAGNITUDE, MAX_URDF_BYTES, ReadError, read_text, show as number};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Most joints (fixed and movable) a chain from base to tip may have: the controller's
/// QP has one variable per movable joint (at most [`crate::qp::MAX_VARIABLES`], also
/// 500), and self-collision checks up to n²/2 link pairs (about 125 000 here). Real
/// arms have under 50.
pub const MAX_CHAIN_JOINTS: usize = 500;

/// Relative slack on the triangle inequality of principal moments, so a flat plate whose
/// moments were rounded when written down (e.g. 0.0833 + 0.0833 vs 0.1667) still loads.
const TRIANGLE_TOLERANCE: f64 = 1e-3;

pub(super) fn load_file(file: PathBuf, options: &UrdfOptions) -> Result<Robot, RobotError> {
    let text = read_text(&file, MAX_URDF_BYTES).map_err(|e| match e {
        ReadError::NotAFile(kind) => RobotError::NotAFile {
            file: file.clone(),
            kind: kind.into(),
        },
        ReadError::TooLarge { size, max } => RobotError::TooLarge {
            file: file.clone(),
            size,
            max,
        },
        other => RobotError::Io {
            file: file.clone(),
            message: other.to_string(),
        },
    })?;
    load_str(&text, file, options)
}

pub(super) fn load_str(
    text: &str,
    file: PathBuf,
    options: &UrdfOptions,
) -> Result<Robot, RobotError> {
    if let Err(limit) = xml_scan::check(text) {
        return Err(match limit {
            XmlLimit::Depth { line } => RobotError::TooDeep {
                file,
                line,
                max: MAX_XML_DEPTH,
            },
            other => {
                let (line, what, max) = other.parts();
                RobotError::TooManyElements {
                    file,
                    line,
                    what: what.into(),
                    max,
                }
            }
        });
    }
    let Some((root, line)) = xml_scan::root(text) else {
        return Err(RobotError::Parse {
            file,
            message: "no XML element in it: a URDF is an XML file whose root element is <robot>"
                .into(),
        });
    };
    if root != "robot" {
        return Err(RobotError::NotUrdf {
            file,
            line,
            root: root.into(),
            looks_like: looks_like(root).into(),
        });
    }
    if let Some((element, line)) = xml_scan::first_with_prefix(text, "xacro:") {
        return Err(RobotError::Xacro {
            file,
            line,
            element: element.into(),
        });
    }
    let urdf = urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse {
        file: file.clone(),
        message: e.to_string(),
    })?;
    Loader {
        file,
        urdf: &urdf,
        packages: &options.packages,
    }
    .chain(options.base.as_deref(), options.tip.as_deref())
}

/// What a file whose root element is `root` (not `<robot>`) looks like, for the message.
fn looks_like(root: &str) -> &'static str {
    match root {
        "sdf" | "model" | "world" => "an SDFormat (Gazebo) description",
        "mujoco" => "an MJCF (MuJoCo) model",
        "COLLADA" => "a COLLADA mesh",
        "xacro" => "a xacro template",
        "urdf" => "a misnamed URDF (the root element of a URDF is <robot>)",
        _ => "some other XML",
    }
}

/// The link tree as [`Loader::chain`] indexed it, and which links are on the chain.
struct Tree<'m, 'u> {
    /// Every link by name.
    links: &'m HashMap<&'u str, &'u urdf_rs::Link>,
    /// The joints whose parent is each link, in URDF order.
    children: &'m HashMap<&'u str, Vec<&'u urdf_rs::Joint>>,
    /// The chain's links.
    on_chain: &'m HashSet<&'u str>,
    /// Every joint by name (for `<mimic joint>`).
    joints: &'m HashMap<&'u str, &'u urdf_rs::Joint>,
}

struct Loader<'a> {
    file: PathBuf,
    urdf: &'a urdf_rs::Robot,
    packages: &'a PackagePaths,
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

/// Whether a URDF number obeys the input rule: finite, of magnitude at most
/// [`MAX_INPUT_MAGNITUDE`] (m, rad, kg, kg·m², m/s or rad/s, N or N·m).
fn in_range(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_INPUT_MAGNITUDE
}

/// `<origin xyz>` and `<origin rpy>` by name.
fn origin_parts(p: &urdf_rs::Pose) -> [(&'static str, &[f64]); 2] {
    [("xyz", &p.xyz.0[..]), ("rpy", &p.rpy.0[..])]
}

/// `[x, y, z]` for messages.
fn vector(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|c| number(*c)).collect();
    format!("[{}]", parts.join(" "))
}

/// Unit vector along `v`, or `None` when `v` is not finite or not longer than 1e-12
/// (lengths that underflow, like 1e-300, included). Scales by the largest component
/// first, so that long finite vectors (1e308) do not overflow to ∞ on the way.
fn unit_axis(v: Vector3<f64>) -> Option<Unit<Vector3<f64>>> {
    if !v.iter().all(|c| c.is_finite()) {
        return None;
    }
    let big = v.amax();
    if !(big > 0.0) {
        return None;
    }
    let scaled = v / big;
    (big * scaled.norm() > 1e-12).then(|| Unit::new_normalize(scaled))
}

/// Why a link's inertia tensor (mass > 0) is not one a rigid body can have, if so:
/// positive moments, positive definite, and principal moments within the triangle
/// inequality up to [`TRIANGLE_TOLERANCE`]. Entries must already be finite.
fn inertia_problem(t: &Matrix3<f64>) -> Option<String> {
    let (ixx, iyy, izz) = (t[(0, 0)], t[(1, 1)], t[(2, 2)]);
    if !(ixx > 0.0 && iyy > 0.0 && izz > 0.0) {
        return Some(format!(
            "expected ixx, iyy, izz > 0, got {ixx}, {iyy}, {izz}"
        ));
    }
    // eigenvalues of the tensor scaled to entries in [-1, 1], so nothing overflows
    let scale = t.amax();
    let mut m: Vec<f64> = (t / scale)
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .collect();
    m.sort_by(f64::total_cmp);
    let [a, b, c] = [m[0], m[1], m[2]];
    let show = |v: f64| v * scale;
    if !(a > 0.0) {
        return Some(format!(
            "principal moments {}, {}, {}: expected all > 0",
            show(a),
            show(b),
            show(c)
        ));
    }
    if a + b < c - TRIANGLE_TOLERANCE * (a + b + c) {
        return Some(format!(
            "principal moments {}, {}, {}: expected the largest to be at most the sum of the other two",
            show(a),
            show(b),
            show(c)
        ));
    }
    None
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
        let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
        for l in &self.urdf.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(RobotError::DuplicateLink {
                    file: file.clone(),
                    link: l.name.clone(),
                });
            }
        }
        let mut joint_names = HashSet::new();
        // parent joint of each child link, and children of each link
        let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &self.urdf.joints {
            if !joint_names.insert(j.name.as_str()) {
                return Err(RobotError::DuplicateJoint {
                    file: file.clone(),
                    joint: j.name.clone(),
                });
            }
            for name in [&j.parent.link, &j.child.link] {
                if !links.contains_key(name.as_str()) {
                    return Err(RobotError::DanglingJoint {
                        file: file.clone(),
                        joint: j.name.clone(),
                        link: name.clone(),
                    });
                }
            }
            if let Some(first) = parent_joint.insert(j.child.link.as_str(), j) {
                return Err(RobotError::TwoParents {
                    file: file.clone(),
                    link: j.child.link.clone(),
                    first: first.name.clone(),
                    second: j.name.clone(),
                });
            }
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }
        self.check_acyclic(&parent_joint)?;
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
        if path.len() > MAX_CHAIN_JOINTS {
            return Err(RobotError::ChainTooLong {
                file: file.clone(),
                base: base.into(),
                tip: tip.into(),
                joints: path.len(),
                max: MAX_CHAIN_JOINTS,
            });
        }
        let on_chain: HashSet<&str> = std::iter::once(base)
            .chain(path.iter().map(|j| j.child.link.as_str()))
            .collect();
        let joints_by_name: HashMap<&str, &urdf_rs::Joint> = self
            .urdf
            .joints
            .iter()
            .map(|j| (j.name.as_str(), j))
            .collect();
        let tree = Tree {
            links: &links,
            children: &children,
            on_chain: &on_chain,
            joints: &joints_by_name,
        };
        let mut chain_links = vec![self.link(links[base], &tree)?];
        let mut joints = Vec::with_capacity(path.len());
        for j in path {
            joints.push(self.joint(j)?);
            chain_links.push(self.link(links[j.child.link.as_str()], &tree)?);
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

    /// Refuses a closed loop of joints. Each link has at most one parent joint here, so
    /// walking up from every link either reaches a root or comes back to itself; links
    /// already cleared are not walked again, so this is linear in the number of links.
    fn check_acyclic(
        &self,
        parent_joint: &HashMap<&str, &urdf_rs::Joint>,
    ) -> Result<(), RobotError> {
        let mut cleared: HashSet<&str> = HashSet::new();
        for l in &self.urdf.links {
            let mut walk: Vec<&str> = Vec::new();
            let mut on_walk: HashMap<&str, usize> = HashMap::new();
            let mut at = l.name.as_str();
            while !cleared.contains(at) {
                if let Some(&k) = on_walk.get(at) {
                    // walk[k] = at is its own ancestor: report the loop from parent to child
                    let mut names = vec![at];
                    names.extend(walk[k..].iter().rev());
                    let closing = parent_joint[walk[walk.len() - 1]];
                    return Err(RobotError::Cycle {
                        file: self.file.clone(),
                        joint: closing.name.clone(),
                        links: names.join(" → "),
                    });
                }
                on_walk.insert(at, walk.len());
                walk.push(at);
                match parent_joint.get(at) {
                    Some(j) => at = j.parent.link.as_str(),
                    None => break,
                }
            }
            cleared.extend(walk);
        }
        Ok(())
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
        // one independent position per movable joint: a coupled one (urdf-rs reads
        // <mimic>) cannot be in the chain; on a fixed joint it couples nothing
        if kind.is_movable()
            && let Some(m) = &j.mimic
        {
            return Err(RobotError::Mimic {
                file: self.file.clone(),
                joint: j.name.clone(),
                mimics: m.joint.clone(),
            });
        }
        let bad = |c: char| matches!(c, ',' | '"' | '[' | ']') || c.is_control();
        if kind.is_movable()
            && (j.name.is_empty() || j.name.trim() != j.name || j.name.contains(bad))
        {
            return Err(RobotError::JointName {
                file: self.file.clone(),
                joint: j.name.clone(),
            });
        }
        self.joint_origin(j)?;
        let axis = if kind.is_movable() {
            unit_axis(Vector3::from(j.axis.xyz.0)).ok_or_else(|| RobotError::Axis {
                file: self.file.clone(),
                joint: j.name.clone(),
                got: vector(&j.axis.xyz.0),
            })?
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

    /// The joint's `<origin>` within the input rule.
    fn joint_origin(&self, j: &urdf_rs::Joint) -> Result<(), RobotError> {
        for (name, v) in origin_parts(&j.origin) {
            self.joint_numbers(j, format!("<origin {name}>"), v)?;
        }
        Ok(())
    }

    /// Numbers `v` of joint `j`'s `field` within the input rule.
    fn joint_numbers(
        &self,
        j: &urdf_rs::Joint,
        field: String,
        v: &[f64],
    ) -> Result<(), RobotError> {
        if v.iter().all(|c| in_range(*c)) {
            return Ok(());
        }
        let got = if v.len() == 1 {
            number(v[0])
        } else {
            vector(v)
        };
        Err(if v.iter().all(|c| c.is_finite()) {
            RobotError::JointOutOfRange {
                file: self.file.clone(),
                joint: j.name.clone(),
                field,
                got,
                max: MAX_INPUT_MAGNITUDE,
            }
        } else {
            RobotError::NonFiniteJoint {
                file: self.file.clone(),
                joint: j.name.clone(),
                field,
                got,
            }
        })
    }

    /// Numbers `v` of link `link`'s `field` within the input rule.
    fn link_numbers(&self, link: &str, field: String, v: &[f64]) -> Result<(), RobotError> {
        if v.iter().all(|c| in_range(*c)) {
            return Ok(());
        }
        let got = if v.len() == 1 {
            number(v[0])
        } else {
            vector(v)
        };
        Err(if v.iter().all(|c| c.is_finite()) {
            RobotError::LinkOutOfRange {
                file: self.file.clone(),
                link: link.into(),
                field,
                got,
                max: MAX_INPUT_MAGNITUDE,
            }
        } else {
            RobotError::NonFiniteLink {
                file: self.file.clone(),
                link: link.into(),
                field,
                got,
            }
        })
    }

    /// Position limits with lower < upper (a continuous joint has none), velocity and
    /// effort > 0, each finite and of magnitude at most [`MAX_INPUT_MAGNITUDE`].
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
            // strict: an empty range leaves nothing to sample or to move in
            if !(in_range(l.lower) && in_range(l.upper) && l.lower < l.upper) {
                return Err(err(format!(
                    "expected lower < upper, both finite and of magnitude ≤ {MAX_INPUT_MAGNITUDE:e}, got lower = {}, upper = {}",
                    l.lower, l.upper
                )));
            }
            (l.lower, l.upper)
        };
        if !(l.velocity > 0.0 && in_range(l.velocity)) {
            return Err(err(format!(
                "expected a finite velocity > 0 and ≤ {MAX_INPUT_MAGNITUDE:e}, got {}",
                l.velocity
            )));
        }
        if !(l.effort > 0.0 && in_range(l.effort)) {
            return Err(err(format!(
                "expected a finite effort > 0 and ≤ {MAX_INPUT_MAGNITUDE:e}, got {}",
                l.effort
            )));
        }
        Ok(JointLimits {
            lower,
            upper,
            velocity: l.velocity,
            effort: l.effort,
        })
    }

    /// Mass properties: mass ≥ 0, origin and inertia entries, each finite and of magnitude
    /// at most [`MAX_INPUT_MAGNITUDE`]; and, when the link has mass, an inertia a rigid body can
    /// have. A massless link's tensor is unused (the simulator gives it a small default
    /// mass), so only its range is checked.
    fn inertial(&self, l: &urdf_rs::Link) -> Result<Inertial, RobotError> {
        let i = &l.inertial;
        let non_finite = |field: String, got: String| RobotError::NonFiniteLink {
            file: self.file.clone(),
            link: l.name.clone(),
            field,
            got,
        };
        let mass = i.mass.value;
        if !(in_range(mass) && mass >= 0.0) {
            return Err(RobotError::Mass {
                file: self.file.clone(),
                link: l.name.clone(),
                got: mass,
            });
        }
        for (name, v) in origin_parts(&i.origin) {
            self.link_numbers(&l.name, format!("<inertial><origin {name}>"), v)?;
        }
        let t = &i.inertia;
        for (name, v) in [
            ("ixx", t.ixx),
            ("ixy", t.ixy),
            ("ixz", t.ixz),
            ("iyy", t.iyy),
            ("iyz", t.iyz),
            ("izz", t.izz),
        ] {
            self.link_numbers(&l.name, format!("<inertia {name}>"), &[v])?;
        }
        let local = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        if mass > 0.0
            && let Some(problem) = inertia_problem(&local)
        {
            return Err(RobotError::Inertia {
                file: self.file.clone(),
                link: l.name.clone(),
                problem,
            });
        }
        let frame = pose(&i.origin);
        let r = frame.rotation.to_rotation_matrix();
        let inertia = r.matrix() * local * r.matrix().transpose();
        if !inertia.iter().all(|v| v.is_finite()) {
            return Err(non_finite(
                "<inertia> turned into link axes by <inertial><origin rpy>".into(),
                format!("{:?}", inertia.as_slice()),
            ));
        }
        Ok(Inertial {
            mass,
            com: Point3::from(frame.translation.vector),
            inertia,
        })
    }

    /// The folder relative mesh paths start from: the URDF's.
    fn urdf_dir(&self) -> &Path {
        match self.file.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        }
    }

    /// Finds and reads a collision mesh of link `l`, in the link frame.
    fn mesh(
        &self,
        l: &urdf_rs::Link,
        filename: &str,
        scale: Vector3<f64>,
        origin: &Isometry3<f64>,
    ) -> Result<mesh::MeshData, RobotError> {
        let problem = |p: MeshProblem| match p {
            MeshProblem::NotFound { looked } => RobotError::MeshNotFound {
                file: self.file.clone(),
                link: l.name.clone(),
                filename: filename.into(),
                looked: looked.join("; "),
            },
            MeshProblem::Unreadable { path, problem } => RobotError::MeshRead {
                file: self.file.clone(),
                link: l.name.clone(),
                filename: filename.into(),
                path,
                problem: Box::new(problem),
            },
        };
        let path = mesh::resolve(filename, self.urdf_dir(), self.packages).map_err(problem)?;
        mesh::read(&path, scale, origin).map_err(problem)
    }

    /// The links below chain link `at` reached through joints outside the chain (depth
    /// first, each link's joints in URDF order), each with its mass properties in `at`'s
    /// frame, every joint on the way held as `held` says. Their inertials are checked as
    /// the chain's are; their collision shapes are not read.
    fn carried<'u>(
        &self,
        at: &str,
        tree: &Tree<'_, 'u>,
    ) -> Result<Vec<(&'u str, Inertial)>, RobotError> {
        let off_chain = |link: &str| -> Vec<&'u urdf_rs::Joint> {
            tree.children.get(link).map_or(Vec::new(), |js| {
                js.iter()
                    .rev()
                    .filter(|j| !tree.on_chain.contains(j.child.link.as_str()))
                    .copied()
                    .collect()
            })
        };
        let mut found = Vec::new();
        let mut stack: Vec<(&'u urdf_rs::Joint, Isometry3<f64>)> = off_chain(at)
            .into_iter()
            .map(|j| (j, Isometry3::identity()))
            .collect();
        while let Some((j, above)) = stack.pop() {
            let here = above * self.held(j, tree)?;
            let child = tree.links[j.child.link.as_str()];
            found.push((child.name.as_str(), self.inertial(child)?.seen_from(&here)));
            stack.extend(off_chain(&child.name).into_iter().map(|j| (j, here)));
        }
        Ok(found)
    }

    /// Pose of a joint's child in its parent's frame with the joint held at rest, for
    /// joints outside the chain, whose positions nothing sets: a revolute or prismatic
    /// joint at position 0 clamped into its `<limit>` (non-finite bounds are not clamped
    /// to); a `<mimic>` joint (revolute, prismatic or continuous) at `offset + multiplier
    /// × rest` of the joint it mimics, clamped into its own `<limit>` (its target must
    /// exist and be off the chain too: a link that moves with a chain joint cannot be
    /// held); any other joint at its `<origin>`.
    fn held(&self, j: &urdf_rs::Joint, tree: &Tree<'_, '_>) -> Result<Isometry3<f64>, RobotError> {
        use urdf_rs::JointType as T;
        self.joint_origin(j)?;
        let origin = pose(&j.origin);
        let clamped = |t: &urdf_rs::Joint, mut p: f64| {
            if matches!(t.joint_type, T::Revolute | T::Prismatic) {
                if t.limit.lower.is_finite() && p < t.limit.lower {
                    p = t.limit.lower;
                }
                if t.limit.upper.is_finite() && p > t.limit.upper {
                    p = t.limit.upper;
                }
            }
            p
        };
        let mut position = clamped(j, 0.0);
        if matches!(j.joint_type, T::Revolute | T::Prismatic | T::Continuous)
            && let Some(m) = &j.mimic
        {
            let target = tree
                .joints
                .get(m.joint.as_str())
                .copied()
                .filter(|t| t.name != j.name)
                .ok_or_else(|| RobotError::MimicTarget {
                    file: self.file.clone(),
                    joint: j.name.clone(),
                    mimics: m.joint.clone(),
                })?;
            let target_on_chain = tree.on_chain.contains(target.child.link.as_str())
                && tree.on_chain.contains(target.parent.link.as_str());
            if target_on_chain && target.joint_type != T::Fixed {
                return Err(RobotError::MimicOfChain {
                    file: self.file.clone(),
                    joint: j.name.clone(),
                    mimics: target.name.clone(),
                });
            }
            let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
            self.joint_numbers(j, "<mimic multiplier>".into(), &[multiplier])?;
            self.joint_numbers(j, "<mimic offset>".into(), &[offset])?;
            position = clamped(j, offset + multiplier * clamped(target, 0.0));
        }
        if position == 0.0 || !matches!(j.joint_type, T::Revolute | T::Prismatic | T::Continuous) {
            return Ok(origin);
        }
        let axis = unit_axis(Vector3::from(j.axis.xyz.0)).ok_or_else(|| RobotError::Axis {
            file: self.file.clone(),
            joint: j.name.clone(),
            got: vector(&j.axis.xyz.0),
        })?;
        let motion = if j.joint_type == T::Prismatic {
            Isometry3::from_parts(
                Translation3::from(axis.into_inner() * position),
                UnitQuaternion::identity(),
            )
        } else {
            Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&axis, position),
            )
        };
        Ok(origin * motion)
    }

    fn link(&self, l: &urdf_rs::Link, tree: &Tree<'_, '_>) -> Result<Link, RobotError> {
        let own = self.inertial(l)?;
        let carried = self.carried(&l.name, tree)?;
        // the URDF's own numbers, bit for bit, unless something carried has mass
        let massive = carried.iter().any(|(_, c)| c.mass > 0.0);
        let mut parts = vec![own];
        parts.extend(carried.iter().map(|(_, c)| *c));
        let inertial = if massive && let Some(m) = Inertial::merged(&parts) {
            let numbers = [m.mass].into_iter().chain(m.com.iter().copied());
            if !numbers.chain(m.inertia.iter().copied()).all(f64::is_finite) {
                return Err(RobotError::NonFiniteLink {
                    file: self.file.clone(),
                    link: l.name.clone(),
                    field: "mass properties merged with the links it carries".into(),
                    got: format!(
                        "mass {}, centre {}, inertia {:?}",
                        m.mass,
                        vector(m.com.coords.as_slice()),
                        m.inertia.as_slice()
                    ),
                });
            }
            m
        } else {
            own
        };
        let mut shapes = Vec::new();
        for c in &l.collision {
            let bad = |shape: &str, problem: String| RobotError::BadShape {
                file: self.file.clone(),
                link: l.name.clone(),
                shape: shape.into(),
                problem,
            };
            let positive = |v: f64| in_range(v) && v > 0.0;
            let geometry = match &c.geometry {
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    for (name, v) in origin_parts(&c.origin) {
                        self.link_numbers(&l.name, format!("<collision><origin {name}>"), v)?;
                    }
                    let scale = Vector3::from(scale.as_ref().map_or([1.0; 3], |s| s.0));
                    if !scale.iter().all(|v| in_range(*v) && *v != 0.0) {
                        return Err(bad(
                            "mesh",
                            format!(
                                "expected a non-zero <mesh scale> of magnitude ≤ {MAX_INPUT_MAGNITUDE:e}, got {}",
                                vector(scale.as_slice())
                            ),
                        ));
                    }
                    let m = self.mesh(l, filename, scale, &pose(&c.origin))?;
                    shapes.push(LinkShape {
                        origin: Isometry3::identity(),
                        geometry: Geometry::Mesh {
                            vertices: m.vertices.into(),
                            triangles: m.triangles.into(),
                            source: Arc::from(filename.as_str()),
                        },
                    });
                    continue;
                }
                urdf_rs::Geometry::Sphere { radius } => {
                    if !positive(*radius) {
                        return Err(bad(
                            "sphere",
                            format!(
                                "expected a finite radius > 0 and ≤ {MAX_INPUT_MAGNITUDE:e} m, got {radius}"
                            ),
                        ));
                    }
                    Geometry::Sphere { radius: *radius }
                }
                urdf_rs::Geometry::Box { size } => {
                    if !size.0.iter().all(|&v| positive(v)) {
                        return Err(bad(
                            "box",
                            format!(
                                "expected finite sizes > 0 and ≤ {MAX_INPUT_MAGNITUDE:e} m, got {}",
                                vector(&size.0)
                            ),
                        ));
                    }
                    Geometry::Box {
                        half_extents: Vector3::from(size.0) / 2.0,
                    }
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    if !positive(*radius) || !positive(*length) {
                        return Err(bad(
                            "cylinder",
                            format!(
                                "expected a finite radius and length > 0 and ≤ {MAX_INPUT_MAGNITUDE:e} m, got radius {radius}, length {length}"
                            ),
                        ));
                    }
                    Geometry::Cylinder {
                        radius: *radius,
                        half_length: length / 2.0,
                    }
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    if !(positive(*radius) && in_range(*length) && *length >= 0.0) {
                        return Err(bad(
                            "capsule",
                            format!(
                                "expected a finite radius > 0 and length ≥ 0, each ≤ {MAX_INPUT_MAGNITUDE:e} m, got radius {radius}, length {length}"
                            ),
                        ));
                    }
                    Geometry::Capsule {
                        radius: *radius,
                        half_length: length / 2.0,
                    }
                }
            };
            for (name, v) in origin_parts(&c.origin) {
                self.link_numbers(&l.name, format!("<collision><origin {name}>"), v)?;
            }
            shapes.push(LinkShape {
                origin: pose(&c.origin),
                geometry,
            });
        }
        Ok(Link {
            name: l.name.clone(),
            inertial,
            carried: carried.iter().map(|(name, _)| name.to_string()).collect(),
            shapes,
        })
    }
}
