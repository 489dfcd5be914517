//! Errors met while loading a chain or using it.

use std::path::PathBuf;

/// What went wrong with a URDF or a joint vector. Fields are named for what they hold;
/// `file` is always the URDF's path.
#[allow(missing_docs)]
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The file could not be read.
    #[error("{}: cannot read the URDF file: {message}", file.display())]
    Io { file: PathBuf, message: String },
    /// The XML or URDF structure is malformed.
    #[error("{}: not a valid URDF: {message}", file.display())]
    Parse { file: PathBuf, message: String },
    /// A link name given by the user is not in the URDF.
    #[error("{}: no link named '{name}' (links: {available})", file.display())]
    UnknownLink {
        file: PathBuf,
        name: String,
        available: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("{}: joint '{joint}' refers to link '{link}', which is not defined", file.display())]
    DanglingJoint {
        file: PathBuf,
        joint: String,
        link: String,
    },
    /// The link graph has no single root.
    #[error("{}: expected exactly one root link, found {found}", file.display())]
    Roots { file: PathBuf, found: String },
    /// The tip is not below the base.
    #[error("{}: link '{tip}' is not below link '{base}'", file.display())]
    NotBelow {
        file: PathBuf,
        base: String,
        tip: String,
    },
    /// The chain branches and no tip link was chosen.
    #[error("{}: the tree below '{base}' has several leaves ({leaves}); choose a tip link", file.display())]
    Branching {
        file: PathBuf,
        base: String,
        leaves: String,
    },
    /// A joint type the chain cannot represent.
    #[error("{}: joint '{joint}' is of type {kind}; supported types are revolute, continuous, prismatic and fixed", file.display())]
    UnsupportedJoint {
        file: PathBuf,
        joint: String,
        kind: String,
    },
    /// A movable joint without usable limits.
    #[error("{}: joint '{joint}': missing or invalid <limit>: {problem}", file.display())]
    Limit {
        file: PathBuf,
        joint: String,
        problem: String,
    },
    /// A joint axis of zero length.
    #[error("{}: joint '{joint}': <axis> must be a non-zero vector", file.display())]
    Axis { file: PathBuf, joint: String },
    /// A mesh used as collision geometry.
    #[error("{}: link '{link}': mesh collision geometry ('{filename}') is not supported; use box, cylinder, sphere or capsule", file.display())]
    MeshCollision {
        file: PathBuf,
        link: String,
        filename: String,
    },
    /// A shape with non-positive or non-finite size.
    #[error("{}: link '{link}': collision {shape} has an invalid size: {problem}", file.display())]
    BadShape {
        file: PathBuf,
        link: String,
        shape: String,
        problem: String,
    },
    /// The chain has no movable joint.
    #[error("{}: no movable joint between '{base}' and '{tip}'", file.display())]
    NoDof {
        file: PathBuf,
        base: String,
        tip: String,
    },
    /// A joint vector of the wrong length.
    #[error("expected {expected} joint values (one per movable joint), got {got}")]
    JointCount { expected: usize, got: usize },
    /// A joint value that is NaN or infinite.
    #[error("joint '{joint}': value is not finite")]
    NonFinite { joint: String },
}
