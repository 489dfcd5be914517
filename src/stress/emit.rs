//! A scenario's world file for a folder of its own: the `[robot]` paths (the URDF and
//! the package folders), relative to the base world, re-rooted where the file is written.

use super::Scenario;
use std::path::{Component, Path, PathBuf};

/// Makes `robot.urdf` (or `robot.mjcf`) and each `robot.package_paths` entry absolute, from `dir` (the
/// base world's folder).
pub(super) fn absolute_paths(robot: &mut toml::Table, dir: &Path) {
    let abs = |p: &str| {
        let joined = dir.join(p);
        std::fs::canonicalize(&joined).unwrap_or(joined)
    };
    for key in ["urdf", "mjcf"] {
        if let Some(toml::Value::String(u)) = robot.get_mut(key) {
            *u = abs(u).display().to_string();
        }
    }
    if let Some(toml::Value::Array(list)) = robot.get_mut("package_paths") {
        for v in list {
            if let toml::Value::String(p) = v {
                *p = abs(p).display().to_string();
            }
        }
    }
}

/// A body table's mesh file (`shape.file`) made absolute against the world's folder
/// `dir`, as [`absolute_paths`] does for the robot's.
pub(super) fn absolute_mesh_path(body: &mut toml::Value, dir: &Path) {
    if let Some(toml::Value::Table(shape)) = body.get_mut("shape")
        && let Some(toml::Value::String(f)) = shape.get_mut("file")
    {
        let joined = dir.join(&*f);
        *f = std::fs::canonicalize(&joined)
            .unwrap_or(joined)
            .display()
            .to_string();
    }
}

/// `path` relative to the folder `dir` (both absolute): `..` up to their common
/// ancestor, then down. `path` itself when they share no root.
fn relative(path: &Path, dir: &Path) -> PathBuf {
    let (p, d): (Vec<Component>, Vec<Component>) =
        (path.components().collect(), dir.components().collect());
    let common = p.iter().zip(&d).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return path.to_path_buf();
    }
    let mut out = PathBuf::new();
    for _ in common..d.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c);
    }
    out
}

impl Scenario {
    /// The world-file text to write into folder `dir`: the URDF and package paths
    /// relative to `dir`, so the folder can be moved together with the robot files.
    pub fn text_for(&self, dir: &Path) -> String {
        let Ok(mut root) = toml::from_str::<toml::Table>(&self.text) else {
            return self.text.clone();
        };
        let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
        let rel = |p: &str| relative(Path::new(p), &dir).display().to_string();
        if let Some(toml::Value::Table(robot)) = root.get_mut("robot") {
            for key in ["urdf", "mjcf"] {
                if let Some(toml::Value::String(u)) = robot.get_mut(key) {
                    *u = rel(u);
                }
            }
            if let Some(toml::Value::Array(list)) = robot.get_mut("package_paths") {
                for v in list {
                    if let toml::Value::String(p) = v {
                        *p = rel(p);
                    }
                }
            }
        }
        toml::to_string(&root).unwrap_or_else(|_| self.text.clone())
    }
}
