//! Where a URDF mesh `filename` is: `package://` through package folders and
//! `ROS_PACKAGE_PATH`, `file://` and plain paths through the URDF's folder.

use super::MeshProblem;
use std::ffi::OsString;
use std::path::{Component, Path, PathBuf};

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

/// The file a URDF mesh `filename` names, for a URDF in folder `urdf_dir`.
pub(in crate::robot) fn resolve(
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
