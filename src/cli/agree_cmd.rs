//! `clearance agree WORLD... --engines rapier,mujoco,kinematic [--runs N]`: the same
//! worlds (or each world's stress seeds) on several engines, their verdicts side by side
//! and every disagreement with its first diverging step.

use clearance::physics::EngineKind;
use clearance::run::{FolderLock, write_atomic};
use clearance::stress::{self, AgreeError, Cases, SeedPlan, Shard};
use clearance::world::World;
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct AgreeArgs {
    /// World files (TOML).
    #[arg(required = true)]
    worlds: Vec<PathBuf>,
    /// Comma-separated engines, the first the reference (default: every engine this
    /// build has).
    #[arg(long)]
    engines: Option<String>,
    /// Run each world's [stress] seeds stress.seed .. stress.seed + N − 1 instead of the
    /// world itself (worlds without a [stress] table are refused).
    #[arg(long, value_name = "N")]
    runs: Option<u64>,
    /// Parallel cases (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Where agreement.json and agreement.md go (default: out/agree, relative to the
    /// working folder).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a value of every world (as for `run`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

pub(crate) fn run(a: AgreeArgs) -> Result<ExitCode> {
    let engines: Vec<EngineKind> = match &a.engines {
        None => EngineKind::built(),
        Some(list) => list
            .split(',')
            .map(|s| EngineKind::parse_available(s.trim()).map_err(|e| miette!("--engines: {e}")))
            .collect::<Result<_>>()?,
    };
    if engines.len() < 2 {
        return Err(miette!(
            "--engines {}: expected at least two engines to compare",
            a.engines.as_deref().unwrap_or_default()
        ));
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=stress::MAX_JOBS).contains(&jobs) {
        return Err(miette!("--jobs {jobs}: expected 1 to {}", stress::MAX_JOBS));
    }
    let worlds: Vec<World> = a
        .worlds
        .iter()
        .map(|p| World::load_with(p, &a.sets).map_err(miette::Report::new))
        .collect::<Result<_>>()?;
    let cases: Vec<Cases> = worlds
        .iter()
        .map(|w| match (a.runs, &w.stress) {
            (None, _) => Ok(Cases::World(w)),
            (Some(n), Some(spec)) => SeedPlan::new(spec.seed, n, Shard::WHOLE)
                .map(|plan| Cases::Seeds(w, plan.seeds()))
                .map_err(|e| miette!("--runs {n}: {e}")),
            (Some(_), None) => Err(miette!(
                "{}: no [stress] table; --runs draws each world's stress seeds, expected worlds that have one",
                w.file.display()
            )),
        })
        .collect::<Result<_>>()?;
    let out = a.out.unwrap_or_else(|| PathBuf::from("out").join("agree"));
    std::fs::create_dir_all(&out)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", out.display()))?;
    // Two processes never write one folder's files at once.
    let _lock = FolderLock::acquire(&out).map_err(|e| miette!("{e}"))?;
    let agreement = stress::agree(&cases, &engines, jobs).map_err(|e| match e {
        AgreeError::World(w) => miette::Report::new(*w),
        e => miette!("{e}"),
    })?;
    let json = serde_json::to_string_pretty(&agreement).into_diagnostic()?;
    let md = agreement.markdown();
    for (name, text) in [("agreement.json", json), ("agreement.md", md.clone())] {
        let path = out.join(name);
        write_atomic(&path, text)
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", path.display()))?;
    }
    out!("{md}")?;
    outln!("wrote {}/agreement.json and agreement.md", out.display())?;
    Ok(ExitCode::SUCCESS)
}
