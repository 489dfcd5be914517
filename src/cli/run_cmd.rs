//! `clearance run WORLD` and `clearance check WORLD`.

use crate::cli::words::{count, count_s, expected_value, mm, mrad, with_unit};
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
        "{}: ok ({}: {}, {}{}, {} s at dt {} s, scheme {}, solver {}, engine {})",
        a.world.display(),
        w.name,
        count_s(w.robot.dof(), "joint"),
        count_s(w.obstacles.len(), "obstacle"),
        if w.environment.is_empty() {
            String::new()
        } else {
            format!(
                ", {}",
                count(
                    w.environment.len(),
                    "environment body",
                    "environment bodies"
                )
            )
        },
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
    let lock = clearance::run::FolderLock::acquire(&out).map_err(|e| miette::miette!("{e}"))?;
    let mut log = clearance::run::EventLog::default();
    let runner = clearance::run::Runner::new(&w);
    let (s, notes) = clearance::run::run_into_locked(runner, &lock, &mut [&mut log])
        .into_diagnostic()
        .wrap_err_with(|| format!("while writing {}", out.display()))?;
    for n in notes {
        eprintln!("warning: {n}");
    }
    outln!(
        "world {} — scheme {}, solver {}, engine {}",
        s.world,
        s.scheme,
        s.solver,
        s.engine
    )?;
    outln!(
        "  {} ({:.3} s simulated, {:.2} s wall, {:.1}× real time)",
        count_s(s.steps, "step"),
        s.duration,
        s.wall_time,
        s.realtime_factor
    )?;
    outln!("  {}", verdict_line(&s))?;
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
            "  collision free; min clearance {}",
            mm(s.min_clearance.overall)
        )?,
        Some(c) => outln!(
            "  CONTACT at t = {:.3} s: link {} shape {} – {} {} (depth {}, force {}); {} in contact",
            c.time,
            c.link,
            c.shape_name,
            if s.environment.per_body.contains_key(&c.obstacle) {
                "environment body"
            } else {
                "obstacle"
            },
            c.obstacle,
            mm(c.depth),
            with_unit(c.force, "N"),
            count_s(s.contact_steps, "step")
        )?,
    }
    for (name, v) in &s.min_clearance.per_obstacle {
        outln!("    clearance to {name}: {}", mm(*v))?;
    }
    let e = &s.environment;
    if let (Some(body), false) = (&e.body, e.per_body.is_empty()) {
        outln!(
            "  environment: min clearance {} (link {} – {body}), apart from the obstacles'",
            mm(e.min_clearance),
            e.link.as_deref().unwrap_or("none within 100 m"),
        )?;
        if e.per_body.len() > 1 {
            for (name, v) in &e.per_body {
                outln!("    clearance to {name}: {}", mm(*v))?;
            }
        }
    }
    if !s.ignored_pairs.is_empty() {
        let pairs: Vec<String> = s
            .ignored_pairs
            .iter()
            .map(|[l, b]| format!("{l}–{b}"))
            .collect();
        outln!(
            "  left out of the judging and the avoidance rows ([judge] ignore): {}",
            pairs.join(", ")
        )?;
    }
    match (&s.first_self_contact, s.min_self_clearance) {
        (Some(c), _) => outln!(
            "  SELF-CONTACT at t = {:.3} s: link {} shape {} – link {} shape {} (depth {}); {} in self-contact",
            c.time,
            c.link,
            c.shape_name,
            c.other,
            c.other_shape_name,
            mm(c.depth),
            count_s(s.self_contact_steps, "step")
        )?,
        (None, Some(d)) => outln!("  no self-contact; min self clearance {}", mm(d))?,
        (None, None) => {}
    }
    outln!(
        "  tracking error max {}, rms {}",
        mm(s.max_tracking_error),
        mm(s.rms_tracking_error)
    )?;
    if let Some(e) = s.max_orientation_error {
        outln!("  orientation error max {}", mrad(e))?;
    }
    outln!(
        "  ½‖θ̇‖² max {}, mean {}; iterations mean {:.1}, max {}",
        with_unit(s.max_objective, "rad²/s²"),
        with_unit(s.mean_objective, "rad²/s²"),
        s.mean_iterations,
        s.max_iterations
    )?;
    outln!(
        "  infeasible steps {}, not converged {} ({}), not built {}, safe actions: track {}, avoid {}, relax {}, hold {}",
        s.infeasible_steps,
        s.not_converged_steps,
        count_s(s.rejected_answers, "rejected answer"),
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
            expected_value(&e.name, &e.relation, e.expected),
            expected_value(&e.name, &e.relation, e.actual)
        )?;
    }
    if !log.events.is_empty() {
        outln!("  the story ({}):", count_s(log.events.len(), "event"))?;
        for line in clearance::run::story(&log.events, 20) {
            outln!("  {line}")?;
        }
    }
    outln!(
        "  wrote {}/summary.json, trace.csv, playback.json, events.jsonl and run.json (clearance explain {} for the whole story)",
        out.display(),
        out.display()
    )?;
    outln!(
        "  see it: clearance view {} (writes {}, a 3D playback to open in a browser); clearance plot {} (the paper's figures)",
        out.display(),
        out.join("playback.html").display(),
        out.display()
    )?;
    Ok(if s.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The run's lead line: the collision verdict beside the task verdict, and the outcome
/// class ("collision free, task kept — avoided").
pub(crate) fn verdict_line(s: &clearance::run::Summary) -> String {
    let collision = if s.divergence.is_some() {
        "DIVERGED".to_string()
    } else if !s.collision_free {
        "COLLIDED".to_string()
    } else if !s.self_collision_free {
        "collision free, but SELF-COLLIDED".to_string()
    } else {
        "collision free".to_string()
    };
    let t = &s.task;
    let within = match t.orientation_tolerance {
        Some(o) => format!("{:.1} mm and {}", 1e3 * t.tolerance, mrad(o)),
        None => format!("{:.1} mm", 1e3 * t.tolerance),
    };
    let task = if t.kept {
        format!("task kept (within {within})")
    } else if let Some(first) = t.first_off {
        let mut worst = format!("worst {:.1} mm", 1e3 * t.worst_position_error);
        if let Some(o) = t.worst_orientation_error {
            worst.push_str(&format!(", {}", mrad(o)));
        }
        format!(
            "task ABANDONED for {:.3} s from t = {:.3} s (longest stretch {:.3} s), {worst} (tolerance {within})",
            t.time_off, first, t.longest_off
        )
    } else {
        "task not kept (the run diverged)".to_string()
    };
    let engaged = match s.first_engaged {
        Some(at) => format!("engaged from t = {at:.3} s"),
        None => "never engaged: no guarded pair came within the engaged distance".to_string(),
    };
    format!("{collision}, {task} — {} ({engaged})", s.outcome)
}
