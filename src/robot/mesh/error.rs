//! Why a mesh file that exists cannot be used: data a caller can match, each naming what
//! was wrong and where in the file (a line for text formats, a byte offset for binary
//! STL). [`crate::RobotError::MeshRead`] adds the URDF, the link and the path.

use crate::input::ReadError;

/// Where in a mesh file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshPlace {
    /// Nowhere in particular (the file as a whole).
    File,
    /// A 1-based line of a text format (ASCII STL, OBJ, COLLADA).
    Line(usize),
    /// A byte offset of a binary format (binary STL).
    Byte(u64),
}

impl std::fmt::Display for MeshPlace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshPlace::File => Ok(()),
            MeshPlace::Line(l) => write!(f, "line {l}: "),
            MeshPlace::Byte(b) => write!(f, "byte {b}: "),
        }
    }
}

/// What is wrong with a mesh file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read (not a regular file, over the size cap, an I/O error).
    #[error("{0}")]
    Read(ReadError),
    /// The file's extension names no format read here.
    #[error(
        "not a mesh this reader reads: extension {extension:?}; expected .stl (binary or ASCII), .obj or .dae (COLLADA)"
    )]
    Format {
        /// The extension, as written (empty when there is none).
        extension: String,
    },
    /// The file is not well-formed in its format.
    #[error("{at}not a valid {format} file: {problem}")]
    Malformed {
        /// "STL", "OBJ" or "COLLADA".
        format: &'static str,
        /// Where.
        at: MeshPlace,
        /// What was found and what was expected.
        problem: String,
    },
    /// A count (vertices, triangles, values, XML elements, nesting) over its limit,
    /// found before anything of that size was allocated.
    #[error("{at}{what}: {count} is more than this reader takes; expected at most {max}")]
    TooMany {
        /// What was counted.
        what: String,
        /// Where the limit was passed.
        at: MeshPlace,
        /// The count (what the file claims, or what was counted so far).
        count: u64,
        /// The limit.
        max: u64,
    },
    /// A vertex that, scaled by `<mesh scale>` and placed by `<collision><origin>`, is not
    /// finite or lies farther than [`crate::input::MAX_INPUT_MAGNITUDE`] m along an axis.
    #[error(
        "vertex {index} (0-based, in file order) is at {got} m in the link frame; expected finite coordinates of magnitude ≤ {max:e} m"
    )]
    OutOfRange {
        /// Its 0-based index among the positions as the file stores them (an STL's
        /// corners three per triangle).
        index: usize,
        /// Its coordinates in the link frame \[m\].
        got: String,
        /// The limit \[m\].
        max: f64,
    },
    /// No triangles: nothing to collide with.
    #[error("the mesh has no triangles")]
    NoTriangles,
    /// The vertices span no volume, so no convex hull can be made of them.
    #[error("the mesh spans no volume ({0}); a collision shape needs one")]
    Flat(&'static str),
}
