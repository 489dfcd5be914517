//! `clearance explain DIR [--seed N]`: the story of a finished run (DIR/events.jsonl), or
//! of one seed of a sweep, re-run from the sweep's own description (DIR/sweep.json).

use clearance::run::{EventLog, Summary, check_run_files, run_to_dir_with_events, story};
use clearance::stress::{SweepIdentity, scenario};
use clearance::world::World;
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct ExplainArgs {
    /// A run's output folder (from `clearance run`), or a sweep's (with --seed).
    dir: PathBuf,
    /// The sweep seed to re-run and explain (DIR is then a sweep folder with sweep.json).
    #[arg(long)]
    seed: Option<u64>,
    /// Where a re-run seed writes its files (default: DIR/seed-N).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print at most this many events.
    #[arg(long, default_value_t = 60)]
    max: usize,
}

pub(crate) fn run(a: ExplainArgs) -> Result<ExitCode> {
    let (summary, events) = match a.seed {
        None => {
            let run = read_run(&a.dir)?;
            // The story told: of one run, or refused.
            let names = ["summary.json", "events.jsonl"];
            if let Some(w) = check_run_files(&a.dir, &names).map_err(|e| miette!("{e}"))? {
                eprintln!("warning: {w}");
            }
            run
        }
        Some(seed) => rerun_seed(&a.dir, seed, a.out.clone())?,
    };
    outln!("{}", crate::cli::run_cmd::verdict_line(&summary))?;
    if events.is_empty() {
        outln!("  no events: nothing came within the margin, no stretch, no contact")?;
    }
    for line in story(&events, a.max) {
        outln!("{line}")?;
    }
    Ok(ExitCode::SUCCESS)
}

/// summary.json and events.jsonl of a run folder.
fn read_run(dir: &std::path::Path) -> Result<(Summary, Vec<clearance::run::Event>)> {
    let read = |name: &str, max: u64| {
        let p = dir.join(name);
        clearance::input::read_text(&p, max)
            .into_diagnostic()
            .wrap_err_with(|| {
                format!(
                    "{}: cannot read it (is {} a run's output folder?)",
                    p.display(),
                    dir.display()
                )
            })
            .map(|t| (p, t))
    };
    let (sp, text) = read("summary.json", clearance::input::MAX_SUMMARY_BYTES)?;
    let summary: Summary = serde_json::from_str(&text)
        .into_diagnostic()
        .wrap_err_with(|| format!("{}: not a run summary", sp.display()))?;
    let (ep, text) = read("events.jsonl", clearance::input::MAX_EVENTS_BYTES)?;
    let events = EventLog::parse(&text)
        .map_err(|(line, e)| miette!("{}:{line}: not an event: {e}", ep.display()))?;
    Ok((summary, events))
}

/// Re-runs `seed` of the sweep in `dir` (its world and overrides from sweep.json).
fn rerun_seed(
    dir: &std::path::Path,
    seed: u64,
    out: Option<PathBuf>,
) -> Result<(Summary, Vec<clearance::run::Event>)> {
    let id = SweepIdentity::read(dir).map_err(|e| miette!("{e}"))?;
    let world = id.world.display().to_string();
    let sets = id.sets;
    if !id.vary.is_empty() {
        return Err(miette!(
            "{}: a --vary sweep's top folder; explain a seed in one variant's folder (DIR/VARIANT)",
            dir.display()
        ));
    }
    let base = World::load_with(&id.world, &sets)?;
    let spec = base
        .stress
        .as_ref()
        .ok_or_else(|| miette!("{world}: the world has no [stress] table"))?;
    let sc = scenario(&base, spec, seed).into_diagnostic()?;
    let out = out.unwrap_or_else(|| dir.join(format!("seed-{seed}")));
    let (s, log) = run_to_dir_with_events(&sc.world, &out)
        .into_diagnostic()
        .wrap_err_with(|| format!("while writing {}", out.display()))?;
    outln!("seed {seed} of {world}, re-run into {}", out.display())?;
    Ok((s, log.events))
}
