//! `clearance robot FILE`: inspect a chain from a URDF, or from an MJCF (with the
//! feature `mujoco`).

use clearance::robot::{PackagePaths, Robot, UrdfOptions};
use miette::{IntoDiagnostic, Result};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// The URDF file, or an MJCF file (root `<mujoco>`: in builds with the feature `mujoco`).
    urdf: PathBuf,
    /// Base link (default: the URDF's root).
    #[arg(long)]
    base: Option<String>,
    /// Tip link (default: the single leaf below the base).
    #[arg(long)]
    tip: Option<String>,
    /// A folder holding ROS packages, for `package://` meshes (repeatable; searched
    /// before ROS_PACKAGE_PATH).
    #[arg(long = "package-path")]
    package_paths: Vec<PathBuf>,
    /// Joint positions [rad or m], comma separated (default: all zero).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    joints: Option<Vec<f64>>,
}

/// An MJCF's chain (no velocity limits: they print as inf).
#[cfg(feature = "mujoco")]
fn mjcf(path: &std::path::Path, o: UrdfOptions) -> Result<Robot> {
    let options = clearance::robot::MjcfOptions {
        base: o.base,
        tip: o.tip,
        velocity_limits: None,
    };
    Robot::from_mjcf_file(path, &options).into_diagnostic()
}

#[cfg(not(feature = "mujoco"))]
fn mjcf(path: &std::path::Path, _: UrdfOptions) -> Result<Robot> {
    Err(miette::miette!(
        "{}: an MJCF file needs MuJoCo's compiler: this build has no feature `mujoco` (eval \"$(scripts/mujoco-setup.sh)\"; cargo build --release --features mujoco)",
        path.display()
    ))
}

pub(crate) fn run(a: Args) -> Result<ExitCode> {
    let options = UrdfOptions {
        base: a.base,
        tip: a.tip,
        packages: PackagePaths::with_env(a.package_paths),
    };
    // An MJCF goes to MuJoCo's compiler where the build has it; elsewhere the URDF
    // reader names it for what it is.
    let robot = if cfg!(feature = "mujoco") && Robot::is_mjcf_file(&a.urdf) {
        mjcf(&a.urdf, options)?
    } else {
        Robot::from_urdf_file_with(&a.urdf, &options).into_diagnostic()?
    };
    let q = a.joints.unwrap_or_else(|| vec![0.0; robot.dof()]);
    robot.check_joint_vector(&q).into_diagnostic()?;
    outln!(
        "robot '{}': {}",
        robot.name,
        crate::cli::words::count(robot.dof(), "movable joint", "movable joints")
    )?;
    outln!(
        "{:<12} {:>10} {:>10} {:>10} {:>10}",
        "joint",
        "lower",
        "upper",
        "velocity",
        "effort"
    )?;
    for (j, l) in robot.movable_joints().zip(robot.limits()) {
        outln!(
            "{:<12} {:>10.4} {:>10.4} {:>10.4} {:>10.2}",
            j.name,
            l.lower,
            l.upper,
            l.velocity,
            l.effort
        )?;
    }
    let f = robot.forward(&q);
    outln!("link positions at q = {q:?} [m]:")?;
    for (i, l) in robot.links.iter().enumerate() {
        let p = f.link_origin(i);
        outln!("{:<12} ({:>8.4}, {:>8.4}, {:>8.4})", l.name, p.x, p.y, p.z)?;
    }
    let meshes: usize = robot
        .links
        .iter()
        .flat_map(|l| &l.shapes)
        .filter(|s| matches!(s.geometry, clearance::robot::Geometry::Mesh { .. }))
        .count();
    if meshes > 0 {
        outln!(
            "{} (collided with as convex hulls)",
            crate::cli::words::count(meshes, "collision mesh", "collision meshes")
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
