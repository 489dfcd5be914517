//! Errors met while loading a chain or using it.

use super::MeshError;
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
    /// An MJCF file MuJoCo's compiler refused, or whose bodies are not a serial chain of
    /// hinge and slide joints with what a chain needs (feature `mujoco`).
    #[error("{}: {problem}", file.display())]
    Mjcf { file: PathBuf, problem: String },
    /// The path is a directory, device, FIFO or socket: reading one can block forever.
    #[error("{}: not a regular file ({kind}); expected a URDF file", file.display())]
    NotAFile { file: PathBuf, kind: String },
    /// The file is larger than any URDF the loader accepts.
    #[error("{}: the URDF file has {size} bytes; expected at most {max}", file.display())]
    TooLarge { file: PathBuf, size: u64, max: u64 },
    /// Elements nested so deep that the recursive XML parser could overflow its stack.
    #[error("{}: XML elements nested more than {max} levels deep (line {line}); expected at most {max}", file.display())]
    TooDeep {
        file: PathBuf,
        line: usize,
        max: usize,
    },
    /// More elements or attributes than any robot description has, counted before
    /// parsing so that the parser's memory stays bounded.
    #[error("{}: more than {max} XML {what} (the limit is passed at line {line}); expected at most {max}", file.display())]
    TooManyElements {
        file: PathBuf,
        line: usize,
        what: String,
        max: usize,
    },
    /// The root element is not `<robot>`: an SDFormat `<sdf>` or `<model>`, an MJCF
    /// `<mujoco>`, or other XML given where a URDF was expected.
    #[error("{}: not a URDF: the root element (line {line}) is <{root}>, as in {looks_like}; expected <robot> (a URDF)", file.display())]
    NotUrdf {
        file: PathBuf,
        line: usize,
        root: String,
        looks_like: String,
    },
    /// A xacro template (`<xacro:…>` elements) given where a URDF was expected.
    #[error("{}: a xacro template, not a URDF: <{element}> at line {line}; expected the URDF it expands to (xacro FILE > robot.urdf)", file.display())]
    Xacro {
        file: PathBuf,
        line: usize,
        element: String,
    },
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
    /// Two `<link>` elements share a name.
    #[error("{}: link '{link}' is defined more than once; expected unique link names", file.display())]
    DuplicateLink { file: PathBuf, link: String },
    /// Two `<joint>` elements share a name.
    #[error("{}: joint '{joint}' is defined more than once; expected unique joint names", file.display())]
    DuplicateJoint { file: PathBuf, joint: String },
    /// A link is the child of more than one joint, so the links do not form a tree.
    #[error("{}: link '{link}' is the child of joints '{first}' and '{second}'; expected at most one parent joint per link", file.display())]
    TwoParents {
        file: PathBuf,
        link: String,
        first: String,
        second: String,
    },
    /// The joints form a closed loop, so the links do not form a tree.
    #[error("{}: joint '{joint}' closes a cycle ({links}); expected the joints to form a tree", file.display())]
    Cycle {
        file: PathBuf,
        joint: String,
        links: String,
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
    /// More joints between base and tip than [`crate::robot::MAX_CHAIN_JOINTS`].
    #[error("{}: the chain from '{base}' to '{tip}' has {joints} joints; expected at most {max} (the controller's QP takes one variable per movable joint)", file.display())]
    ChainTooLong {
        file: PathBuf,
        base: String,
        tip: String,
        joints: usize,
        max: usize,
    },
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
    /// A movable joint of the chain whose position follows another joint's (`<mimic>`):
    /// the chain has one independent position per movable joint. A `<mimic>` joint
    /// outside the chain is held at rest following the joint it mimics at rest (see
    /// [`crate::robot::Link::carried`]); on a fixed joint it couples nothing and is ignored.
    #[error("{}: joint '{joint}' in the chain mimics joint '{mimics}' (<mimic>); coupled joints are not supported: expected a base and tip whose chain runs through no <mimic> joint", file.display())]
    Mimic {
        file: PathBuf,
        joint: String,
        mimics: String,
    },
    /// A `<mimic>` joint outside the chain naming a joint that does not exist (or itself).
    #[error("{}: joint '{joint}' mimics joint '{mimics}' (<mimic joint>), which is not another joint of the URDF", file.display())]
    MimicTarget {
        file: PathBuf,
        joint: String,
        mimics: String,
    },
    /// A `<mimic>` joint outside the chain that follows a movable joint in the chain: its
    /// links would move with the chain, which links carried off the chain cannot.
    #[error("{}: joint '{joint}' outside the chain mimics joint '{mimics}' in the chain (<mimic>); the links below it would move with '{mimics}', but links off the chain are held still: expected a chain whose tip is below '{joint}', or no <mimic> on a chain joint", file.display())]
    MimicOfChain {
        file: PathBuf,
        joint: String,
        mimics: String,
    },
    /// A movable joint's name cannot head a trace.csv column (`q[NAME]`): empty, with
    /// a comma, quote, bracket or control character, or with surrounding whitespace.
    #[error("{}: joint name {joint:?} becomes a trace.csv column; expected a non-empty name without ',', '\"', '[', ']', control characters or surrounding spaces", file.display())]
    JointName { file: PathBuf, joint: String },
    /// A movable joint without usable limits.
    #[error("{}: joint '{joint}': missing or invalid <limit>: {problem}", file.display())]
    Limit {
        file: PathBuf,
        joint: String,
        problem: String,
    },
    /// A joint axis that is not finite or too short to normalise.
    #[error("{}: joint '{joint}': <axis xyz> must be a finite, non-zero vector, got {got}", file.display())]
    Axis {
        file: PathBuf,
        joint: String,
        got: String,
    },
    /// A NaN or infinite number in a joint (its `<origin>`).
    #[error("{}: joint '{joint}': {field} must be finite, got {got}", file.display())]
    NonFiniteJoint {
        file: PathBuf,
        joint: String,
        field: String,
        got: String,
    },
    /// A finite number in a joint's `<origin>` beyond [`crate::input::MAX_INPUT_MAGNITUDE`].
    #[error("{}: joint '{joint}': {field} must be of magnitude ≤ {max:e} (the rule for every length and angle read), got {got}", file.display())]
    JointOutOfRange {
        file: PathBuf,
        joint: String,
        field: String,
        got: String,
        max: f64,
    },
    /// A finite number in a link (inertial or collision origin, inertia entry) beyond
    /// [`crate::input::MAX_INPUT_MAGNITUDE`].
    #[error("{}: link '{link}': {field} must be of magnitude ≤ {max:e} (the rule for every length, angle, mass and inertia read), got {got}", file.display())]
    LinkOutOfRange {
        file: PathBuf,
        link: String,
        field: String,
        got: String,
        max: f64,
    },
    /// A NaN or infinite number in a link (inertial or collision origin, inertia entry).
    #[error("{}: link '{link}': {field} must be finite, got {got}", file.display())]
    NonFiniteLink {
        file: PathBuf,
        link: String,
        field: String,
        got: String,
    },
    /// A negative or non-finite link mass.
    #[error("{}: link '{link}': <mass value> must be finite, ≥ 0 (0 means massless) and ≤ {:e} kg, got {got}", file.display(), crate::input::MAX_INPUT_MAGNITUDE)]
    Mass {
        file: PathBuf,
        link: String,
        got: f64,
    },
    /// An inertia tensor no rigid body can have, on a link with mass.
    #[error("{}: link '{link}': <inertia> must be positive definite with principal moments obeying the triangle inequality: {problem}", file.display())]
    Inertia {
        file: PathBuf,
        link: String,
        problem: String,
    },
    /// A collision mesh file that is nowhere it was looked for.
    #[error("{}: link '{link}': collision mesh '{filename}' not found; looked in: {looked}", file.display())]
    MeshNotFound {
        file: PathBuf,
        link: String,
        filename: String,
        looked: String,
    },
    /// A collision mesh file that exists but cannot be read or used: `problem` says what
    /// and where in the mesh file.
    #[error("{}: link '{link}': cannot use collision mesh '{filename}' ({}): {problem}", file.display(), path.display())]
    MeshRead {
        file: PathBuf,
        link: String,
        filename: String,
        path: PathBuf,
        problem: Box<MeshError>,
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
