//! URDF `<mesh>` collision geometry: where a mesh file is, reading it (STL binary and
//! ASCII, OBJ, COLLADA through mesh-loader), and its triangles placed in the link frame.
//!
//! Only the triangles are kept here (plain nalgebra); the physics layer turns them into
//! convex hulls ([`crate::physics::convexify_meshes`]).

use super::urdf::{ReadError, read_capped};
use nalgebra::{Isometry3, Point3, Vector3};
use std::ffi::OsString;
use std::path::{Component, Path, PathBuf};

/// Largest mesh file read [bytes]: a bound on the memory a wrong path can take.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// Where `package://PKG/rest` mesh paths are looked for, in this order: each folder of
/// `folders` (as `folder/PKG/rest`, or `folder/rest` when the folder itself is named
/// PKG), then each folder of `ros_package_path` (colon separated, the same way), then the
/// URDF's own folder and its ancestors, if one of them is named PKG (a package that
/// carries its URDF inside it).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PackagePaths {
    /// Folders that hold packages, searched first, in order.
    pub folders: Vec<PathBuf>,
    /// The value of `ROS_PACKAGE_PATH` (colon-separated folders), searched next.
    pub ros_package_path: Option<OsString>,
}

impl PackagePaths {
    /// `folders`, then the `ROS_PACKAGE_PATH` of this process's environment.
    pub fn with_env(folders: Vec<PathBuf>) -> Self {
        PackagePaths {
            folders,
            ros_package_path: std::env::var_os("ROS_PACKAGE_PATH"),
        }
    }

    /// `folders` only: the environment is not consulted.
    pub fn only(folders: Vec<PathBuf>) -> Self {
        PackagePaths {
            folders,
            ros_package_path: None,
        }
    }

    /// The search roots in order: `(folder, where it came from)`.
    fn roots(&self) -> Vec<(PathBuf, &'static str)> {
        let mut out: Vec<(PathBuf, &'static str)> = self
            .folders
            .iter()
            .map(|f| (f.clone(), "package_paths"))
            .collect();
        if let Some(ros) = &self.ros_package_path {
            out.extend(
                std::env::split_paths(ros)
                    .filter(|p| !p.as_os_str().is_empty())
                    .map(|p| (p, "ROS_PACKAGE_PATH")),
            );
        }
        out
    }
}

/// Why a mesh could not be had, before the loader adds the URDF and the link.
#[derive(Debug)]
pub(super) enum MeshProblem {
    /// No candidate path exists: the filename and every place looked.
    NotFound { looked: Vec<String> },
    /// The file exists but cannot be used.
    Unreadable { path: PathBuf, message: String },
}

/// The file a URDF mesh `filename` names, for a URDF in folder `urdf_dir`.
pub(super) fn resolve(
    filename: &str,
    urdf_dir: &Path,
    packages: &PackagePaths,
) -> Result<PathBuf, MeshProblem> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (pkg, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let inner = Path::new(inner);
        let mut looked = Vec::new();
        if pkg.is_empty() || inner.as_os_str().is_empty() || escapes(inner) {
            return Err(MeshProblem::NotFound {
                looked: vec![format!(
                    "nowhere: expected package://PACKAGE/PATH with a relative PATH inside the package, got '{filename}'"
                )],
            });
        }
        for (root, from) in packages.roots() {
            let candidates = [
                Some(root.join(pkg).join(inner)),
                (root.file_name().is_some_and(|n| n == pkg)).then(|| root.join(inner)),
            ];
            for c in candidates.into_iter().flatten() {
                if c.exists() {
                    return Ok(c);
                }
                looked.push(format!("{} ({from})", c.display()));
            }
        }
        // A package that holds its URDF: an ancestor of the URDF's folder named PKG.
        let mut found_named = false;
        for dir in urdf_dir.ancestors() {
            if dir.file_name().is_some_and(|n| n == pkg) {
                found_named = true;
                let c = dir.join(inner);
                if c.exists() {
                    return Ok(c);
                }
                looked.push(format!("{} (the URDF's own package)", c.display()));
            }
        }
        if !found_named {
            looked.push(format!(
                "no folder named '{pkg}' holds the URDF ({})",
                urdf_dir.display()
            ));
        }
        if packages.ros_package_path.is_none() {
            looked.push("ROS_PACKAGE_PATH is not set".into());
        }
        return Err(MeshProblem::NotFound { looked });
    }
    let plain = filename.strip_prefix("file://").unwrap_or(filename);
    let path = Path::new(plain);
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        urdf_dir.join(path)
    };
    if path.exists() {
        Ok(path)
    } else {
        Err(MeshProblem::NotFound {
            looked: vec![path.display().to_string()],
        })
    }
}

/// True when a package-relative path leaves its package (`..`, or absolute).
fn escapes(p: &Path) -> bool {
    p.components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
}

/// A triangle mesh in the link frame.
#[derive(Debug, Clone)]
pub(super) struct MeshData {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

/// Reads the mesh at `path`, scales it by `scale` (in its own frame) and places it by
/// `origin` (the `<collision><origin>`), so that the vertices are in the link frame.
pub(super) fn read(
    path: &Path,
    scale: Vector3<f64>,
    origin: &Isometry3<f64>,
) -> Result<MeshData, MeshProblem> {
    let bad = |message: String| MeshProblem::Unreadable {
        path: path.to_path_buf(),
        message,
    };
    let bytes = read_capped(path, MAX_MESH_BYTES).map_err(|e| {
        bad(match e {
            ReadError::Io(m) => m,
            ReadError::NotAFile(kind) => format!("not a regular file ({kind})"),
            ReadError::TooLarge(size) => {
                format!("the file has {size} bytes; expected at most {MAX_MESH_BYTES}")
            }
        })
    })?;
    // Materials (.mtl) are never read: only the geometry counts.
    let scene = mesh_loader::Loader::default()
        .merge_meshes(true)
        .load_from_slice_with_reader(&bytes, path, |_: &Path| -> std::io::Result<Vec<u8>> {
            Err(std::io::Error::other("materials are not read"))
        })
        .map_err(|e| {
            bad(format!(
                "not a mesh this loader reads (STL, OBJ, COLLADA): {e}"
            ))
        })?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for m in &scene.meshes {
        let base = vertices.len() as u32;
        for v in &m.vertices {
            let p = Point3::new(
                f64::from(v[0]) * scale.x,
                f64::from(v[1]) * scale.y,
                f64::from(v[2]) * scale.z,
            );
            if !p.coords.iter().all(|c| c.is_finite()) {
                return Err(bad(format!("a vertex is not finite: {v:?}")));
            }
            vertices.push(origin * p);
        }
        for f in &m.faces {
            if f.iter().any(|&i| i as usize >= m.vertices.len()) {
                return Err(bad(format!(
                    "a face {f:?} refers past the {} vertices",
                    m.vertices.len()
                )));
            }
            triangles.push([base + f[0], base + f[1], base + f[2]]);
        }
    }
    if triangles.is_empty() {
        return Err(bad("the mesh has no triangles".into()));
    }
    if let Some(why) = flat(&vertices) {
        return Err(bad(format!(
            "the mesh spans no volume ({why}); a collision shape needs one"
        )));
    }
    Ok(MeshData {
        vertices,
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
