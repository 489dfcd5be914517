//! `clearance run WORLD` and `clearance check WORLD`.

use clearance::world::World;
use miette::{IntoDiagnostic, Result, WrapErr};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct RunArgs {
    /// The world file (TOML).
    world: PathBuf,
    /// Where to write summary.json, trace.csv and playback.json (default: out/<world
    /// name>, relative to the working folder; the world file's own paths are relative to
    /// the world file).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a world value, e.g. --set controller.scheme=none (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

#[derive(clap::Args)]
pub(crate) struct CheckArgs {
    /// The world file (TOML).
    world: PathBuf,
    /// Override a world value (as for `run`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

pub(crate) fn check(a: CheckArgs) -> Result<ExitCode> {
    let w = World::load_with(&a.world, &a.sets)?;
    outln!(
        "{}: ok ({}: {} joints, {} obstacles, {} s at dt {} s, scheme {}, solver {}, engine {})",
        a.world.display(),
        w.name,
        w.robot.dof(),
        w.obstacles.len(),
        w.sim.duration,
        w.sim.dt,
        w.controller.scheme,
        w.controller.solver,
        w.sim.engine
    )?;
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn run(a: RunArgs) -> Result<ExitCode> {
    let w = World::load_with(&a.world, &a.sets)?;
    let out = a.out.unwrap_or_else(|| PathBuf::from("out").join(&w.name));
    let s = clearance::run::run_to_dir(&w, &out)
        .into_diagnostic()
        .wrap_err_with(|| format!("while writing {}", out.display()))?;
    outln!(
        "world {} — scheme {}, solver {}, engine {}",
        s.world,
        s.scheme,
        s.solver,
        s.engine
    )?;
    outln!(
        "  steps {} ({:.3} s simulated, {:.2} s wall, {:.1}× real time)",
        s.steps,
        s.duration,
        s.wall_time,
        s.realtime_factor
    )?;
    if let Some(d) = &s.divergence {
        outln!(
            "  DIVERGED at t = {:.3} s: {} is not finite; the run stopped there (not collision free)",
            d.time,
            d.what
        )?;
    }
    match &s.first_contact {
        None if s.divergence.is_some() => {}
        None if s.min_clearance.per_obstacle.is_empty() => {
            outln!("  collision free; no obstacles")?
        }
        None => outln!(
            "  collision free; min clearance {:.4} m",
            s.min_clearance.overall
        )?,
        Some(c) => outln!(
            "  CONTACT at t = {:.3} s: link {} shape {} – obstacle {} (depth {:.4} m, force {:.2} N); {} steps in contact",
            c.time,
            c.link,
            c.shape_name,
            c.obstacle,
            c.depth,
            c.force,
            s.contact_steps
        )?,
    }
    for (name, v) in &s.min_clearance.per_obstacle {
        outln!("    clearance to {name}: {v:.4} m")?;
    }
    match (&s.first_self_contact, s.min_self_clearance) {
        (Some(c), _) => outln!(
            "  SELF-CONTACT at t = {:.3} s: link {} shape {} – link {} shape {} (depth {:.4} m); {} steps in self-contact",
            c.time,
            c.link,
            c.shape_name,
            c.other,
            c.other_shape_name,
            c.depth,
            s.self_contact_steps
        )?,
        (None, Some(d)) => outln!("  no self-contact; min self clearance {d:.4} m")?,
        (None, None) => {}
    }
    outln!(
        "  tracking error max {:.3e} m, rms {:.3e} m",
        s.max_tracking_error,
        s.rms_tracking_error
    )?;
    if let Some(e) = s.max_orientation_error {
        outln!("  orientation error max {e:.3e} rad")?;
    }
    outln!(
        "  ½‖θ̇‖² max {:.3e}, mean {:.3e}; iterations mean {:.1}, max {}",
        s.max_objective,
        s.mean_objective,
        s.mean_iterations,
        s.max_iterations
    )?;
    outln!(
        "  infeasible steps {}, not converged {} ({} rejected answers), not built {}, safe actions: track {}, avoid {}, relax {}, hold {}",
        s.infeasible_steps,
        s.not_converged_steps,
        s.rejected_answers,
        s.not_built_steps,
        s.track_steps,
        s.avoid_steps,
        s.relax_steps,
        s.hold_steps
    )?;
    for e in &s.expectations {
        outln!(
            "  expect {}: {} (expected {} {}, got {})",
            e.name,
            if e.pass { "pass" } else { "FAIL" },
            e.relation,
            e.expected,
            e.actual
        )?;
    }
    outln!(
        "  wrote {}/summary.json, trace.csv and playback.json",
        out.display()
    )?;
    Ok(if s.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
