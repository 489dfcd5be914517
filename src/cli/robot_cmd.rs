//! `clearance robot URDF`: inspect a chain.

use clearance::robot::Robot;
use miette::{IntoDiagnostic, Result};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// The URDF file.
    urdf: PathBuf,
    /// Base link (default: the URDF's root).
    #[arg(long)]
    base: Option<String>,
    /// Tip link (default: the single leaf below the base).
    #[arg(long)]
    tip: Option<String>,
    /// Joint positions [rad or m], comma separated (default: all zero).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    joints: Option<Vec<f64>>,
}

pub(crate) fn run(a: Args) -> Result<ExitCode> {
    let robot =
        Robot::from_urdf_file(&a.urdf, a.base.as_deref(), a.tip.as_deref()).into_diagnostic()?;
    let q = a.joints.unwrap_or_else(|| vec![0.0; robot.dof()]);
    robot.check_joint_vector(&q).into_diagnostic()?;
    outln!("robot '{}': {} movable joints", robot.name, robot.dof())?;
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
    Ok(ExitCode::SUCCESS)
}
