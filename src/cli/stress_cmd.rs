//! `clearance stress WORLD --runs N [--vary KEY=V1,V2 ...]` and `clearance stress-report
//! DIR...`.

use crate::cli::words::count_s;
use clearance::report::plot::{Format, render};
use clearance::run::FolderLock;
use clearance::stress::{
    self, RunRecord, SeedPlan, Shard, SweepIdentity, Variant, VariantWorldError,
};
use clearance::world::World;
use indicatif::{ProgressBar, ProgressStyle};
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct StressArgs {
    /// A world file with a [stress] table.
    world: PathBuf,
    /// Number of seeds: stress.seed, stress.seed + 1, ... (before sharding).
    #[arg(long, default_value_t = 100)]
    runs: u64,
    /// Parallel runs (default: all cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Where runs.jsonl and summary.json go (default: out/<world name>-stress, relative
    /// to the working folder). With --vary, one folder per variant inside it.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only seeds ≡ K mod M, e.g. --shard 0/4; `auto` takes K and M from a Slurm job
    /// array or a Kubernetes Indexed Job (see docs/cluster.md).
    #[arg(long, value_name = "K/M|auto")]
    shard: Option<String>,
    /// The shard count for `--shard auto` under Kubernetes (else CLEARANCE_SHARD_COUNT).
    #[arg(long, value_name = "M")]
    shard_count: Option<u64>,
    /// Skip seeds already in DIR/runs.jsonl (per variant).
    #[arg(long)]
    resume: bool,
    /// Write the scenario of this seed to DIR/<name>_seed<SEED>.toml and stop.
    #[arg(long, value_name = "SEED")]
    emit_world: Option<u64>,
    /// Override a base-world value, e.g. --set controller.scheme=sign (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Run every seed under each value, e.g. --vary controller.scheme=inequality,sign
    /// (repeatable: the cross product); writes DIR/<variant>/ and DIR/comparison.*.
    #[arg(long = "vary", value_name = "KEY=V1,V2,...")]
    vary: Vec<String>,
}

#[derive(clap::Args)]
pub(crate) struct ReportArgs {
    /// Sweep directories (shards) holding runs.jsonl, or --vary sweeps holding one
    /// folder per variant. All must be the same sweep (world, --set, --vary, code).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write the merged summary.json or comparison (default: `merged` beside the
    /// first directory).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Merge sweeps of different worlds (a benchmark set such as worlds/bench/, whose
    /// worlds draw distinct seeds); --set, --vary and code must still agree.
    #[arg(long)]
    combine_worlds: bool,
}

/// A library error as a report (the message names file, place and what was expected).
fn report_err(e: impl std::error::Error + Send + Sync + 'static) -> miette::Report {
    miette!("{e}")
}

fn warn_all(notes: &[String]) {
    for n in notes {
        eprintln!("warning: {n}");
    }
}

/// Loads every variant's world first: a bad value anywhere is refused before a run.
fn load_all(a: &StressArgs, variants: &[Variant]) -> Result<Vec<World>> {
    stress::load_variants(&a.world, &a.sets, variants).map_err(|e| match e {
        VariantWorldError::World {
            variant,
            sets,
            error,
        } => {
            let r = miette::Report::new(*error);
            if sets.is_empty() {
                r
            } else {
                r.wrap_err(format!("variant {variant} ({})", sets.join(" ")))
            }
        }
        e => report_err(e),
    })
}

/// Runs one variant's pending seeds into the folder `claim` holds, printing progress.
fn sweep_variant(
    base: &World,
    plan: &SeedPlan,
    claim: &stress::Claim,
    jobs: usize,
) -> Result<Vec<RunRecord>> {
    warn_all(&claim.notes);
    let dir = claim.lock.dir();
    let (seeds, done) = stress::pending(plan, dir).map_err(report_err)?;
    eprintln!(
        "stress {}: {} to run ({} already done), {}, into {}",
        base.name,
        count_s(seeds.len(), "seed"),
        done,
        count_s(jobs, "job"),
        dir.display()
    );
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(seeds.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} ETA {eta}")
                .expect("a valid template"),
        );
        b
    });
    // Without a terminal (a log, a pipe): a line at each tenth of the seeds and at the
    // end, never one a run.
    let tenth = |done: usize, total: usize| 10 * done / total.max(1);
    let progress = |done: usize, total: usize, collisions: usize| match &bar {
        Some(b) => {
            b.set_position(done as u64);
            b.set_message(count_s(collisions, "collision"));
        }
        None if done == total || tenth(done, total) > tenth(done.saturating_sub(1), total) => {
            eprintln!(
                "stress: {done}/{total} done ({} %), {}",
                100 * done / total.max(1),
                count_s(collisions, "collision")
            );
        }
        None => {}
    };
    let v = stress::run_variant(base, &seeds, dir, jobs, &progress).map_err(report_err)?;
    if let Some(b) = bar {
        b.finish();
    }
    warn_all(&v.notes);
    out!("{}", v.summary)?;
    outln!(
        "{} in {:.1} s wall ({:.1} runs/s); wrote {}",
        count_s(v.ran, "run"),
        v.wall,
        v.ran as f64 / v.wall.max(1e-9),
        v.summary_path.display()
    )?;
    Ok(v.records)
}

/// Writes comparison.json, comparison.md and the collision-rate figure (SVG and PNG).
fn write_comparison(out: &Path, variants: &[(String, Vec<String>, Vec<RunRecord>)]) -> Result<()> {
    let c = stress::write_comparison(out, variants).map_err(report_err)?;
    for format in [Format::Svg, Format::Png] {
        let path = out.join(format!("comparison.{}", format.ext()));
        render(&c.chart(), &path, format).map_err(|e| miette!("{e}"))?;
    }
    out!("{}", c.markdown())?;
    outln!(
        "wrote {}/comparison.json, comparison.md, comparison.svg and comparison.png",
        out.display()
    )?;
    Ok(())
}

pub(crate) fn stress(a: StressArgs) -> Result<ExitCode> {
    if a.shard_count.is_some() && a.shard.as_deref() != Some("auto") {
        return Err(miette!(
            "--shard-count gives the count to --shard auto (a Kubernetes Indexed Job); with --shard K/M the count is M"
        ));
    }
    let shard = match a.shard.as_deref() {
        None => Shard::WHOLE,
        Some("auto") => {
            Shard::from_env(|k| std::env::var(k).ok(), a.shard_count).map_err(report_err)?
        }
        Some(s) => s.parse::<Shard>().map_err(report_err)?,
    };
    let variants = stress::variants(&a.vary).map_err(report_err)?;
    let worlds = load_all(&a, &variants)?;
    let first = &worlds[0];
    let spec = first
        .stress
        .clone()
        .expect("load_variants checks the [stress] table");
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-stress", first.name)));
    std::fs::create_dir_all(&out)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", out.display()))?;
    if let Some(seed) = a.emit_world {
        if !a.vary.is_empty() {
            return Err(miette!(
                "--emit-world writes one scenario; pick the variant with --set instead of --vary"
            ));
        }
        let sc = stress::scenario(first, &spec, seed)?;
        let path = out.join(format!("{}_seed{seed}.toml", first.name));
        clearance::run::write_atomic(&path, sc.text_for(&out))
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", path.display()))?;
        outln!(
            "wrote {} ({})",
            path.display(),
            count_s(sc.params.obstacles, "obstacle")
        )?;
        return Ok(ExitCode::SUCCESS);
    }
    let plan = SeedPlan::new(spec.seed, a.runs, shard).map_err(report_err)?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=stress::MAX_JOBS).contains(&jobs) {
        return Err(miette!("--jobs {jobs}: expected 1 to {}", stress::MAX_JOBS));
    }
    if stress::CODE_VERSION.ends_with("unknown") {
        eprintln!(
            "warning: this build does not know its commit (no git at build time; set CLEARANCE_COMMIT when building), so stress-report cannot tell builds apart"
        );
    }
    if a.vary.is_empty() {
        let id = SweepIdentity::new(first, &a.world, &a.sets, &[], &plan);
        let claim = stress::claim(&out, &id, a.resume).map_err(report_err)?;
        sweep_variant(first, &plan, &claim, jobs)?;
        return Ok(ExitCode::SUCCESS);
    }
    let id = SweepIdentity::new(first, &a.world, &a.sets, &a.vary, &plan);
    let top = stress::claim_top(&out, &id, a.resume).map_err(report_err)?;
    warn_all(&top.notes);
    let mut all = Vec::new();
    for (v, world) in variants.iter().zip(&worlds) {
        let dir = out.join(&v.name);
        let sets: Vec<String> = a.sets.iter().chain(&v.sets).cloned().collect();
        let id = SweepIdentity::new(world, &a.world, &sets, &[], &plan);
        let claim = stress::claim(&dir, &id, a.resume).map_err(report_err)?;
        outln!("variant {} ({})", v.name, v.sets.join(" "))?;
        let records = sweep_variant(world, &plan, &claim, jobs)?;
        all.push((v.name.clone(), v.sets.clone(), records));
    }
    write_comparison(&out, &all)?;
    Ok(ExitCode::SUCCESS)
}

/// Merges the records of `dirs` into `out/summary.json`.
fn merge_into(dirs: &[PathBuf], out: &Path, combine_worlds: bool) -> Result<Vec<RunRecord>> {
    let (records, notes) = stress::read_all(dirs, combine_worlds).map_err(report_err)?;
    warn_all(&notes);
    stress::write_summary(out, &records).map_err(report_err)?;
    Ok(records)
}

pub(crate) fn report(a: ReportArgs) -> Result<ExitCode> {
    let same = stress::same_sweep(&a.dirs, a.combine_worlds).map_err(report_err)?;
    warn_all(&same.notes);
    let out = a
        .out
        .unwrap_or_else(|| a.dirs[0].parent().unwrap_or(Path::new(".")).join("merged"));
    stress::check_out(&out, &a.dirs).map_err(report_err)?;
    let claim = FolderLock::acquire(&out).map_err(report_err)?;
    if let Some(w) = claim.takeover_warning() {
        eprintln!("warning: {w}");
    }
    for p in clearance::run::remove_stale_partials(&out).into_diagnostic()? {
        eprintln!(
            "warning: removed {}, left by a process that is no longer running",
            p.display()
        );
    }
    let vary = same.identity.map(|i| i.vary).unwrap_or_default();
    if vary.is_empty() {
        let records = merge_into(&a.dirs, &out, a.combine_worlds)?;
        out!("{}", stress::summarize(&records))?;
        outln!("wrote {}/summary.json", out.display())?;
        return Ok(ExitCode::SUCCESS);
    }
    // A --vary sweep: merge each variant's folders, then compare.
    let variants = stress::variants(&vary).map_err(report_err)?;
    let mut all = Vec::new();
    for v in &variants {
        let dirs: Vec<PathBuf> = a.dirs.iter().map(|d| d.join(&v.name)).collect();
        let same = stress::same_sweep(&dirs, a.combine_worlds).map_err(report_err)?;
        warn_all(&same.notes);
        let dir = out.join(&v.name);
        std::fs::create_dir_all(&dir).into_diagnostic()?;
        let records = merge_into(&dirs, &dir, a.combine_worlds)?;
        all.push((v.name.clone(), v.sets.clone(), records));
    }
    write_comparison(&out, &all)?;
    Ok(ExitCode::SUCCESS)
}
