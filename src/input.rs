//! Inputs within bounds: the physical range every length and position read from a file
//! must lie in, the size cap of each kind of input file, and the one guarded reader all
//! of them go through.
//!
//! The guarded reader refuses anything that is not a regular file from its metadata,
//! before opening it (`/dev/zero` never ends, opening a FIFO blocks until a writer comes),
//! checks what was opened again (the path may have been replaced meanwhile) and never
//! reads past the cap, even from a file that grows while it is read.

use std::io::Read;
use std::path::Path;

/// The largest magnitude a number read from a world file, a URDF or a mesh may have
/// (in its unit: m, rad, kg, s …; a mesh vertex in metres after `<mesh scale>`): beyond
/// it a value is a typo or an attempt to overflow the physics (a 1e200 box, a 1e160
/// joint origin), not a scene. Shared by the world loader, the URDF loader and the mesh
/// readers.
pub const MAX_INPUT_MAGNITUDE: f64 = 1e6;

/// Largest world file read \[bytes\] (the bundled ones are under 10 kB).
pub const MAX_WORLD_BYTES: u64 = 16 << 20;

/// Largest URDF file read \[bytes\]: far above any real robot description, and a bound
/// on the memory a wrong path (a log, a disk image) can take.
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// Largest mesh file read \[bytes\]; what a mesh may hold once read is bounded by
/// [`crate::robot::MAX_MESH_TRIANGLES`], [`crate::robot::MAX_MESH_POSITIONS`] and
/// [`crate::robot::MAX_MESH_VERTICES`].
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// Largest trace.csv read back (`plot`) \[bytes\]: a 1 000 000-step run (the most a
/// world may ask) of the paper's world (7 joints, 42 columns, 446 bytes a row) writes
/// 0.45 GB.
pub const MAX_TRACE_BYTES: u64 = 2 << 30;

/// Largest playback.json read back (`view`, `plot`) \[bytes\]: the paper's world writes
/// 241 bytes a step, 0.24 GB for 1 000 000 steps.
pub const MAX_PLAYBACK_BYTES: u64 = 2 << 30;

/// Largest events.jsonl read back (`view`, `plot`, `explain`) \[bytes\].
pub const MAX_EVENTS_BYTES: u64 = 1 << 30;

/// Largest summary.json or sweep.json read back \[bytes\] (they are a few kB).
pub const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// Largest runs.jsonl read (`stress --resume`, `stress-report`) \[bytes\]: the most runs a
/// sweep may plan (10 million) at about 0.9 kB a record (stress_fast's) is 9 GB. The
/// file is read whole, so reporting a sweep that large takes that much memory.
pub const MAX_RUNS_BYTES: u64 = 16 << 30;

/// A number for a message: as written for everyday sizes, in exponent form beyond
/// (`1.7e308`, not 309 digits).
pub(crate) fn show(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// Why a file could not be read whole.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The operating system's message (no such file, permission denied …).
    #[error("{0}")]
    Io(String),
    /// The path is a directory, device, FIFO or socket, named here.
    #[error("not a regular file ({0})")]
    NotAFile(&'static str),
    /// The file is over the cap for its kind.
    #[error("the file has {size} bytes; expected at most {max}")]
    TooLarge {
        /// Its size (or what was read of it) \[bytes\].
        size: u64,
        /// The cap \[bytes\].
        max: u64,
    },
    /// The file is not UTF-8 text (for [`read_text`]).
    #[error("not UTF-8 text: {0}")]
    NotText(String),
}

impl ReadError {
    /// True when the path does not exist (for inputs that are optional).
    pub fn is_not_found(&self) -> bool {
        matches!(self, ReadError::Io(m) if m.starts_with(NOT_FOUND))
    }
}

/// How [`ReadError::Io`] starts for a missing file (the message follows).
const NOT_FOUND: &str = "no such file: ";

fn io(e: std::io::Error) -> ReadError {
    if e.kind() == std::io::ErrorKind::NotFound {
        ReadError::Io(format!("{NOT_FOUND}{e}"))
    } else {
        ReadError::Io(e.to_string())
    }
}

/// Opens `file` for reading if it is a regular file of at most `max` bytes (checked on
/// the path's metadata before opening, and again on what was opened); the handle never
/// yields more than `max + 1` bytes. For readers that stream (the `qp` input).
pub fn open_regular(file: &Path, max: u64) -> Result<std::io::Take<std::fs::File>, ReadError> {
    let regular = |meta: &std::fs::Metadata| -> Result<(), ReadError> {
        if !meta.is_file() {
            return Err(ReadError::NotAFile(file_kind(&meta.file_type())));
        }
        if meta.len() > max {
            return Err(ReadError::TooLarge {
                size: meta.len(),
                max,
            });
        }
        Ok(())
    };
    regular(&std::fs::metadata(file).map_err(io)?)?;
    let handle = std::fs::File::open(file).map_err(io)?;
    regular(&handle.metadata().map_err(io)?)?;
    Ok(handle.take(max.saturating_add(1)))
}

/// Reads a regular file of at most `max` bytes whole (see [`open_regular`]).
pub fn read_capped(file: &Path, max: u64) -> Result<Vec<u8>, ReadError> {
    let mut handle = open_regular(file, max)?;
    let len = handle.get_ref().metadata().map_err(io)?.len();
    let mut bytes = Vec::with_capacity(len.min(max) as usize);
    handle.read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > max {
        return Err(ReadError::TooLarge {
            size: bytes.len() as u64,
            max,
        });
    }
    Ok(bytes)
}

/// Reads a regular UTF-8 text file of at most `max` bytes whole (see [`read_capped`]).
pub fn read_text(file: &Path, max: u64) -> Result<String, ReadError> {
    String::from_utf8(read_capped(file, max)?).map_err(|e| ReadError::NotText(e.to_string()))
}

/// What a non-regular file is, for the error message.
fn file_kind(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a plain file"
    }
}
