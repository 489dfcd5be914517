//! The arm: a serial chain loaded from a URDF, and its kinematics.
//!
//! Pure nalgebra; no physics engine. `links[0]` is the chosen base link and
//! `joints[i]` connects `links[i]` (parent) to `links[i + 1]` (child).

mod dynamics;
mod error;
mod kinematics;
mod mass;
mod mesh;
#[cfg(feature = "mujoco")]
mod mjcf;
mod urdf;
mod xml_scan;

pub use crate::input::{MAX_MESH_BYTES, MAX_URDF_BYTES};
pub use error::RobotError;
pub use kinematics::Frames;
pub use mesh::{
    MAX_MESH_POSITIONS, MAX_MESH_TRIANGLES, MAX_MESH_VERTICES, MeshError, MeshParts, MeshPlace,
    PackagePaths, read_mesh,
};
#[cfg(feature = "mujoco")]
pub use mjcf::MjcfOptions;
pub use urdf::MAX_CHAIN_JOINTS;
pub use xml_scan::{MAX_XML_ATTRIBUTES, MAX_XML_DEPTH, MAX_XML_ELEMENTS};

use nalgebra::{Isometry3, Matrix3, Point3, Unit, Vector3};
use std::path::PathBuf;
use std::sync::Arc;

/// How a joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis` within position limits \[rad\].
    Revolute,
    /// Rotation about `axis` without position limits \[rad\].
    Continuous,
    /// Translation along `axis` within position limits \[m\].
    Prismatic,
    /// No motion: the child is rigidly attached.
    Fixed,
}

impl JointKind {
    /// True for joints that contribute a degree of freedom.
    pub fn is_movable(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

/// Limits of a movable joint, in the joint's units (rad or m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position (−∞ for a continuous joint).
    pub lower: f64,
    /// Highest position (+∞ for a continuous joint).
    pub upper: f64,
    /// Largest speed [rad/s or m/s], symmetric.
    pub velocity: f64,
    /// Largest torque [N·m] or force \[N\] the actuator gives.
    pub effort: f64,
}

/// One joint of the chain.
#[derive(Debug, Clone)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Pose of the joint frame in the parent link frame (URDF `<origin>`).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame (URDF `<axis>`).
    pub axis: Unit<Vector3<f64>>,
    /// Limits; `None` only for fixed joints.
    pub limits: Option<JointLimits>,
}

/// A collision shape. Primitives are centred at their origin, cylinders and capsules
/// along z; a mesh's vertices are already in the link frame (its [`LinkShape::origin`] is
/// the identity).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A ball of `radius` \[m\].
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// A box of half extents \[m\].
    Box {
        /// Half extents along x, y, z \[m\].
        half_extents: Vector3<f64>,
    },
    /// A cylinder of `radius` and half length along z \[m\].
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Half length along z \[m\].
        half_length: f64,
    },
    /// A capsule: segment of half length along z, swept by a ball of `radius` \[m\].
    Capsule {
        /// Radius \[m\].
        radius: f64,
        /// Half length along z \[m\].
        half_length: f64,
    },
    /// A URDF `<mesh>`, collided with as the convex hull of its vertices. As loaded, the
    /// vertices and triangles are the file's (scaled, in the link frame);
    /// [`crate::physics::convexify_meshes`] replaces them by the hull's own (or by the
    /// parts of a convex decomposition, one `Mesh` each).
    Mesh {
        /// Vertices in the link frame, after `<mesh scale>` \[m\].
        vertices: Arc<[Point3<f64>]>,
        /// Triangles as indices into `vertices`.
        triangles: Arc<[[u32; 3]]>,
        /// The URDF `filename` it came from.
        source: Arc<str>,
    },
}

/// A collision shape placed in its link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkShape {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub geometry: Geometry,
}

/// Mass properties of a link, in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the link frame \[m\].
    pub com: Point3<f64>,
    /// Inertia tensor about the centre of mass, in link-frame axes [kg·m²].
    pub inertia: Matrix3<f64>,
}

/// One link of the chain.
#[derive(Debug, Clone)]
pub struct Link {
    /// The URDF link name.
    pub name: String,
    /// Mass properties of the link and of every link in [`Link::carried`], as one rigid
    /// body (zero mass when none of them has any): what the mass matrix and the simulated
    /// body move. The URDF's own `<inertial>` when the link carries nothing with mass.
    pub inertial: Inertial,
    /// The links outside the chain that hang off this one through joints that are not
    /// in the chain (depth first, each link's joints in URDF order). Each is held where
    /// its joints put it at position 0, clamped into a revolute or prismatic joint's
    /// `<limit>` (continuous, floating, planar and spherical joints at their `<origin>`),
    /// a `<mimic>` joint at `offset + multiplier ×` the rest position of the joint it
    /// mimics, which must be off the chain too: the Panda's fingers closed, at 0 of
    /// [0, 0.04] m.
    /// Their mass properties are merged into [`Link::inertial`]; their collision shapes
    /// are not (a URDF whose off-chain links should collide gives their shapes to the
    /// chain link, as `robots/panda/panda.urdf` does for the fingers).
    pub carried: Vec<String>,
    /// Collision shapes (the link's own; see [`Link::carried`]).
    pub shapes: Vec<LinkShape>,
}

/// A serial chain from a base link to a tip link.
///
/// ```
/// use clearance::{Point3, Robot};
///
/// let pa10 = Robot::from_urdf_file("urdf/pa10.urdf", None, Some("tool"))?;
/// let q0 = [0.0, -std::f64::consts::FRAC_PI_4, 0.0, std::f64::consts::FRAC_PI_2, 0.0,
///           -std::f64::consts::FRAC_PI_4, 0.0];
/// // The paper's start pose puts the tool at (0.0212, 0, 1.0446) m.
/// let tool = pa10.end_effector(&q0);
/// assert!((tool - Point3::new(0.0212, 0.0, 1.0446)).norm() < 1e-4);
/// // The tool point's Jacobian Je: 3 rows, one column per joint.
/// let je = pa10.forward(&q0).point_jacobian(pa10.tip(), &tool);
/// assert_eq!(je.shape(), (3, 7));
/// # Ok::<(), clearance::RobotError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Robot {
    /// The URDF robot name.
    pub name: String,
    /// The file it was loaded from (empty when loaded from a string).
    pub source: PathBuf,
    /// Links from base to tip.
    pub links: Vec<Link>,
    /// `joints[i]` moves `links[i + 1]` relative to `links[i]`. Private, read through
    /// [`Robot::joints`]: `movable` indexes it, so nothing may change it after loading.
    joints: Vec<Joint>,
    /// Indices into `joints` of the movable joints, in chain order.
    movable: Vec<usize>,
}

impl Robot {
    fn new(name: String, source: PathBuf, links: Vec<Link>, joints: Vec<Joint>) -> Self {
        let movable = joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.kind.is_movable())
            .map(|(i, _)| i)
            .collect();
        Robot {
            name,
            source,
            links,
            joints,
            movable,
        }
    }

    /// The chain's joints, fixed ones included: `joints()[i]` moves `links[i + 1]`
    /// relative to `links[i]`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Number of degrees of freedom n (movable joints).
    pub fn dof(&self) -> usize {
        self.movable.len()
    }

    /// Indices into `joints` of the movable joints; position k of a joint vector
    /// belongs to `joints[movable()[k]]`.
    pub fn movable(&self) -> &[usize] {
        &self.movable
    }

    /// The movable joints in joint-vector order.
    pub fn movable_joints(&self) -> impl Iterator<Item = &Joint> {
        self.movable.iter().map(|&i| &self.joints[i])
    }

    /// Limits of the movable joints in joint-vector order.
    pub fn limits(&self) -> Vec<JointLimits> {
        self.movable_joints()
            .map(|j| j.limits.expect("movable joints carry limits"))
            .collect()
    }

    /// Index of the link named `name`, if it is in the chain.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the tip link (the end effector's frame).
    pub fn tip(&self) -> usize {
        self.links.len() - 1
    }

    /// Checks that `q` has one entry per movable joint, all finite.
    pub fn check_joint_vector(&self, q: &[f64]) -> Result<(), RobotError> {
        if q.len() != self.dof() {
            return Err(RobotError::JointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            return Err(RobotError::NonFinite {
                joint: self.joints[self.movable[k]].name.clone(),
            });
        }
        Ok(())
    }

    /// Loads the chain from a URDF file. `base` and `tip` default to the URDF's root link
    /// and the single leaf below the base; `package://` meshes are looked for through
    /// `ROS_PACKAGE_PATH` (see [`PackagePaths`]).
    pub fn from_urdf_file(
        path: impl Into<PathBuf>,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Robot, RobotError> {
        urdf::load_file(path.into(), &UrdfOptions::new(base, tip))
    }

    /// Loads the chain from URDF text; `source` names it in errors (and its folder anchors
    /// relative mesh paths).
    pub fn from_urdf_str(
        text: &str,
        source: impl Into<PathBuf>,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Robot, RobotError> {
        urdf::load_str(text, source.into(), &UrdfOptions::new(base, tip))
    }

    /// Loads the chain from an MJCF file through MuJoCo's compiler (feature `mujoco`):
    /// `base` and `tip` bodies default to the first body under the world and the single
    /// leaf below it; MJCF has no joint velocity limits, so `options` gives them.
    #[cfg(feature = "mujoco")]
    pub fn from_mjcf_file(
        path: impl Into<PathBuf>,
        options: &MjcfOptions,
    ) -> Result<Robot, RobotError> {
        mjcf::load_file(path.into(), options)
    }

    /// Whether the file at `path` is an MJCF (its root element `<mujoco>`), for callers
    /// that take either description; false when it cannot be read.
    pub fn is_mjcf_file(path: &std::path::Path) -> bool {
        crate::input::read_text(path, MAX_URDF_BYTES)
            .ok()
            .is_some_and(|t| matches!(xml_scan::root(&t), Some(("mujoco", _))))
    }

    /// Loads the chain from a URDF file with every option.
    pub fn from_urdf_file_with(
        path: impl Into<PathBuf>,
        options: &UrdfOptions,
    ) -> Result<Robot, RobotError> {
        urdf::load_file(path.into(), options)
    }

    /// Loads the chain from URDF text with every option; `source` names it in errors and
    /// its folder anchors relative mesh paths.
    pub fn from_urdf_str_with(
        text: &str,
        source: impl Into<PathBuf>,
        options: &UrdfOptions,
    ) -> Result<Robot, RobotError> {
        urdf::load_str(text, source.into(), options)
    }
}

/// How to load a URDF: the chain's ends and where `package://` meshes are.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct UrdfOptions {
    /// Base link (default: the URDF's root).
    pub base: Option<String>,
    /// Tip link (default: the single leaf below the base).
    pub tip: Option<String>,
    /// Where `package://` paths are looked for.
    pub packages: PackagePaths,
}

impl UrdfOptions {
    /// These ends, with `ROS_PACKAGE_PATH` from the environment as the only package path.
    pub fn new(base: Option<&str>, tip: Option<&str>) -> Self {
        UrdfOptions {
            base: base.map(str::to_string),
            tip: tip.map(str::to_string),
            packages: PackagePaths::with_env(Vec::new()),
        }
    }
}
