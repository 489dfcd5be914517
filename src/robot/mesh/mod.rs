//! URDF `<mesh>` collision geometry: where a mesh file is ([`paths`]), reading it within
//! bounds, and its triangles placed in the link frame.
//!
//! Each format has a reader of its own here — STL binary and ASCII ([`stl`]), OBJ
//! ([`obj`]), COLLADA triangles ([`collada`]) — that checks every count a file claims
//! (a binary STL's triangle count, a COLLADA `count`, `offset` or `stride`) against the
//! budget before allocating for it, never recurses on the file's structure, and keeps
//! only positions and triangles. The budget per mesh: a file of at most
//! [`MAX_MESH_BYTES`], at most [`MAX_MESH_POSITIONS`] positions read and
//! [`MAX_MESH_TRIANGLES`] triangles (84 MB kept at most), at most [`MAX_MESH_VERTICES`]
//! distinct vertices used (what bounds the hull's time), COLLADA's XML within the
//! element and nesting limits of [`super::xml_scan`]; every reader is linear in the
//! file's size.
//!
//! Only the triangles are kept here (plain nalgebra); the physics layer turns them into
//! convex hulls ([`crate::physics::convexify_meshes`]).

mod collada;
mod error;
mod obj;
mod paths;
mod stl;

pub use error::{MeshError, MeshPlace};
pub use paths::PackagePaths;
pub(super) use paths::resolve;

use crate::input::{MAX_INPUT_MAGNITUDE, MAX_MESH_BYTES, read_capped, show};
use nalgebra::{Isometry3, Point3, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Most triangles a mesh may have (after OBJ polygons and COLLADA polygons, fans and
/// strips are split into triangles).
pub const MAX_MESH_TRIANGLES: usize = 1_000_000;

/// Most positions a mesh file may hold as it stores them (STL three per triangle, OBJ
/// and COLLADA also those no triangle uses), before shared ones are merged.
pub const MAX_MESH_POSITIONS: usize = 3 * MAX_MESH_TRIANGLES;

/// Most distinct vertices a mesh's triangles may use: what its convex hull is made of,
/// and the hull's time grows faster than linearly with it (points all on a sphere, the
/// worst case: 20 000 in 0.3 s, 100 000 in 3 s, 200 000 in 16 s, 1 000 000 in over
/// 5 min). A detailed collision mesh has a few thousand.
pub const MAX_MESH_VERTICES: usize = 100_000;

/// Why a mesh could not be had, before the loader adds the URDF and the link.
#[derive(Debug)]
pub(super) enum MeshProblem {
    /// No candidate path exists: the filename and every place looked.
    NotFound { looked: Vec<String> },
    /// The file exists but cannot be used.
    Unreadable { path: PathBuf, problem: MeshError },
}

/// A triangle mesh in the link frame.
#[derive(Debug, Clone)]
pub(super) struct MeshData {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

/// A mesh being read, within the budget: every vertex and triangle is counted before it
/// is stored.
#[derive(Debug, Default)]
struct Builder {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

impl Builder {
    /// Refuses `more` items on top of `have` when that passes `max`.
    fn room(
        what: &str,
        have: usize,
        more: u64,
        max: usize,
        at: MeshPlace,
    ) -> Result<(), MeshError> {
        let count = have as u64 + more;
        if count > max as u64 {
            return Err(MeshError::TooMany {
                what: what.into(),
                at,
                count,
                max: max as u64,
            });
        }
        Ok(())
    }

    /// Refuses `more` positions beyond the budget, before they are read.
    fn vertex_room(&self, more: u64, at: MeshPlace) -> Result<(), MeshError> {
        Self::room(
            "positions",
            self.vertices.len(),
            more,
            MAX_MESH_POSITIONS,
            at,
        )
    }

    /// Refuses `more` triangles beyond the budget, before they are read.
    fn triangle_room(&self, more: u64, at: MeshPlace) -> Result<(), MeshError> {
        Self::room(
            "triangles",
            self.triangles.len(),
            more,
            MAX_MESH_TRIANGLES,
            at,
        )
    }

    fn vertex(&mut self, p: Point3<f64>, at: MeshPlace) -> Result<(), MeshError> {
        self.vertex_room(1, at)?;
        self.vertices.push(p);
        Ok(())
    }

    fn triangle(&mut self, t: [u32; 3], at: MeshPlace) -> Result<(), MeshError> {
        self.triangle_room(1, at)?;
        self.triangles.push(t);
        Ok(())
    }
}

/// Reads the mesh at `path`, scales it by `scale` (in its own frame) and places it by
/// `origin` (the `<collision><origin>`), so that the vertices are in the link frame.
pub(super) fn read(
    path: &Path,
    scale: Vector3<f64>,
    origin: &Isometry3<f64>,
) -> Result<MeshData, MeshProblem> {
    read_file(path, scale, origin).map_err(|problem| MeshProblem::Unreadable {
        path: path.to_path_buf(),
        problem,
    })
}

/// A mesh's distinct vertices \[m\] and its triangles (indices into the vertices).
pub type MeshParts = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// Reads the mesh file at `path` (STL, OBJ or COLLADA, by its extension) within the
/// same bounds as a URDF's meshes, scaled per axis by `scale`: its distinct vertices
/// \[m\] and triangles. For bodies outside the arm (a world's environment meshes).
pub fn read_mesh(path: &Path, scale: Vector3<f64>) -> Result<MeshParts, MeshError> {
    read_file(path, scale, &Isometry3::identity()).map(|m| (m.vertices, m.triangles))
}

fn read_file(
    path: &Path,
    scale: Vector3<f64>,
    origin: &Isometry3<f64>,
) -> Result<MeshData, MeshError> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let reader: fn(&[u8]) -> Result<Builder, MeshError> = match extension.as_str() {
        "stl" => stl::read,
        "obj" => obj::read,
        "dae" => collada::read,
        _ => {
            return Err(MeshError::Format {
                extension: path
                    .extension()
                    .map(|e| e.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            });
        }
    };
    let bytes = read_capped(path, MAX_MESH_BYTES).map_err(MeshError::Read)?;
    let Builder {
        mut vertices,
        triangles,
    } = reader(&bytes)?;
    drop(bytes);
    let n = vertices.len();
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= n))
    {
        // every reader checks its indices; this is the last line of defence
        return Err(MeshError::Malformed {
            format: "mesh",
            at: MeshPlace::File,
            problem: format!("a triangle {t:?} refers past the {n} vertices"),
        });
    }
    if triangles.is_empty() {
        return Err(MeshError::NoTriangles);
    }
    // Every vertex a triangle uses, placed in the link frame and within range (those
    // no triangle uses are dropped below, unchecked).
    let mut used = vec![false; n];
    for t in &triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    for (index, v) in vertices.iter_mut().enumerate().filter(|(i, _)| used[*i]) {
        let raw = *v;
        let p = origin * Point3::new(raw.x * scale.x, raw.y * scale.y, raw.z * scale.z);
        if !p
            .iter()
            .all(|c| c.is_finite() && c.abs() <= MAX_INPUT_MAGNITUDE)
        {
            return Err(MeshError::OutOfRange {
                index,
                got: format!("[{} {} {}]", show(p.x), show(p.y), show(p.z)),
                max: MAX_INPUT_MAGNITUDE,
            });
        }
        *v = p;
    }
    drop(used);
    // The hull is made of the vertices: keep those a triangle uses (an OBJ or a
    // COLLADA source may hold more), each once (STL repeats them per triangle).
    let Builder {
        vertices,
        triangles,
    } = distinct(Builder {
        vertices,
        triangles,
    })?;
    if let Some(why) = flat(&vertices) {
        return Err(MeshError::Flat(why));
    }
    Ok(MeshData {
        vertices,
        triangles,
    })
}

/// The distinct vertices the triangles use, in the order first used, and the triangles
/// renumbered; refused past [`MAX_MESH_VERTICES`] (the map never holds more).
fn distinct(mesh: Builder) -> Result<Builder, MeshError> {
    let Builder {
        vertices,
        mut triangles,
    } = mesh;
    // exact duplicates only, by bit pattern (−0 as 0)
    let key = |p: &Point3<f64>| p.coords.map(|c| (c + 0.0).to_bits());
    let mut index: HashMap<nalgebra::Vector3<u64>, u32> = HashMap::new();
    let mut kept = Vec::new();
    for t in &mut triangles {
        for i in t.iter_mut() {
            let p = vertices[*i as usize];
            let next = kept.len() as u32;
            let k = *index.entry(key(&p)).or_insert(next);
            if k == next {
                if kept.len() == MAX_MESH_VERTICES {
                    return Err(MeshError::TooMany {
                        what: "distinct vertices (what the convex hull is made of)".into(),
                        at: MeshPlace::File,
                        count: MAX_MESH_VERTICES as u64 + 1,
                        max: MAX_MESH_VERTICES as u64,
                    });
                }
                kept.push(p);
            }
            *i = k;
        }
    }
    Ok(Builder {
        vertices: kept,
        triangles,
    })
}

/// Why `points` span no volume, if they do not: fewer than four affinely independent
/// points, up to a millionth of their extent.
fn flat(points: &[Point3<f64>]) -> Option<&'static str> {
    let a = points[0];
    let (b, ab) = points
        .iter()
        .map(|p| (*p, (p - a).norm()))
        .max_by(|x, y| x.1.total_cmp(&y.1))?;
    if !(ab > 0.0) {
        return Some("all its vertices coincide");
    }
    let tol = 1e-6 * ab;
    let u = (b - a) / ab;
    let (c, bc) = points
        .iter()
        .map(|p| (*p, ((p - a) - u * u.dot(&(p - a))).norm()))
        .max_by(|x, y| x.1.total_cmp(&y.1))?;
    if bc <= tol {
        return Some("its vertices lie on a line");
    }
    let n = u.cross(&(c - a)).normalize();
    let h = points
        .iter()
        .map(|p| n.dot(&(p - a)).abs())
        .fold(0.0, f64::max);
    (h <= tol).then_some("its vertices lie in a plane")
}
