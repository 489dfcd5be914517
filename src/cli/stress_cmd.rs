//! `clearance stress WORLD --runs N` and `clearance stress-report DIR...`.

use clearance::stress::{self, RunRecord, SeedPlan};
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
    /// Where runs.jsonl and summary.json go (default: out/<world name>-stress).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only seeds ≡ K mod M, e.g. --shard 0/4 (an array job's index and size).
    #[arg(long, value_name = "K/M")]
    shard: Option<String>,
    /// Skip seeds already in DIR/runs.jsonl.
    #[arg(long)]
    resume: bool,
    /// Write the scenario of this seed to DIR/<name>_seed<SEED>.toml and stop.
    #[arg(long, value_name = "SEED")]
    emit_world: Option<u64>,
    /// Override a base-world value, e.g. --set controller.scheme=sign (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

#[derive(clap::Args)]
pub(crate) struct ReportArgs {
    /// Sweep directories (shards) holding runs.jsonl.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write the merged summary.json (default: the first directory).
    #[arg(long)]
    out: Option<PathBuf>,
}

fn parse_shard(s: &str) -> Result<(u64, u64)> {
    let parsed = s
        .split_once('/')
        .and_then(|(k, m)| Some((k.trim().parse::<u64>().ok()?, m.trim().parse::<u64>().ok()?)))
        .filter(|(k, m)| *m > 0 && k < m);
    parsed.ok_or_else(|| miette!("--shard '{s}': expected K/M with 0 ≤ K < M, e.g. 0/4"))
}

fn write_summary(dir: &Path, records: &[RunRecord]) -> Result<stress::StressSummary> {
    let summary = stress::summarize(records);
    let json = serde_json::to_string_pretty(&summary).into_diagnostic()?;
    let path = dir.join("summary.json");
    clearance::run::write_atomic(&path, json + "\n")
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", path.display()))?;
    Ok(summary)
}

pub(crate) fn stress(a: StressArgs) -> Result<ExitCode> {
    let shard = a
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()?
        .unwrap_or((0, 1));
    let base = World::load_with(&a.world, &a.sets)?;
    let Some(spec) = base.stress.clone() else {
        return Err(miette!(
            "{}: no [stress] table; expected one describing the scenario family (see README)",
            a.world.display()
        ));
    };
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-stress", base.name)));
    std::fs::create_dir_all(&out)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", out.display()))?;
    if let Some(seed) = a.emit_world {
        let sc = stress::scenario(&base, &spec, seed)?;
        let path = out.join(format!("{}_seed{seed}.toml", base.name));
        clearance::run::write_atomic(&path, &sc.text)
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", path.display()))?;
        outln!(
            "wrote {} ({} obstacles)",
            path.display(),
            sc.params.obstacles
        )?;
        return Ok(ExitCode::SUCCESS);
    }
    let plan = SeedPlan::new(spec.seed, a.runs, shard).map_err(|e| miette!("{e}"))?;
    let runs_path = out.join("runs.jsonl");
    if !a.resume && runs_path.exists() {
        return Err(miette!(
            "{} exists; pass --resume to continue that sweep, or choose another --out",
            runs_path.display()
        ));
    }
    // What the sweep is: a resumed sweep must be the same one.
    let identity = serde_json::json!({
        "world": std::fs::canonicalize(&a.world).unwrap_or_else(|_| a.world.clone()),
        "sets": a.sets,
    });
    let identity_path = out.join("sweep.json");
    if a.resume && identity_path.exists() {
        let before: serde_json::Value = std::fs::read_to_string(&identity_path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or(serde_json::Value::Null);
        if before != identity {
            return Err(miette!(
                "{} was written by another sweep ({before}); expected {identity}. Resume with the same world and --set values, or choose another --out",
                identity_path.display()
            ));
        }
    }
    clearance::run::write_atomic(&identity_path, identity.to_string() + "\n")
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", identity_path.display()))?;
    let done = stress::done_seeds(&runs_path).into_diagnostic()?;
    let seeds: Vec<u64> = plan
        .seeds()
        .into_iter()
        .filter(|s| !done.contains(s))
        .collect();
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    eprintln!(
        "stress {}: {} seeds to run ({} already done), {jobs} jobs, into {}",
        base.name,
        seeds.len(),
        done.len(),
        out.display()
    );
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(seeds.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} ETA {eta}")
                .expect("a valid template"),
        );
        b
    });
    let every = (seeds.len() / 20).max(1);
    let progress = |done: usize, total: usize, collisions: usize| match &bar {
        Some(b) => {
            b.set_position(done as u64);
            b.set_message(format!("{collisions} collisions"));
        }
        None if done.is_multiple_of(every) || done == total => {
            eprintln!("stress: {done}/{total} done, {collisions} collisions");
        }
        None => {}
    };
    let started = std::time::Instant::now();
    stress::sweep(
        &seeds,
        jobs,
        &runs_path,
        &|seed| stress::run_seed(&base, seed),
        &progress,
    )
    .into_diagnostic()
    .wrap_err_with(|| format!("while writing {}", runs_path.display()))?;
    if let Some(b) = bar {
        b.finish();
    }
    let wall = started.elapsed().as_secs_f64();
    let (records, notes) = stress::read_records_noting(&runs_path).into_diagnostic()?;
    for n in notes {
        eprintln!("warning: {n}");
    }
    let summary = write_summary(&out, &records)?;
    out!("{summary}")?;
    outln!(
        "{} runs in {wall:.1} s wall ({:.1} runs/s); wrote {}/summary.json",
        seeds.len(),
        seeds.len() as f64 / wall.max(1e-9),
        out.display()
    )?;
    Ok(ExitCode::SUCCESS)
}

pub(crate) fn report(a: ReportArgs) -> Result<ExitCode> {
    let mut records = Vec::new();
    for d in &a.dirs {
        let path = d.join("runs.jsonl");
        if !path.exists() {
            return Err(miette!(
                "{}: no runs.jsonl; expected a stress output directory",
                d.display()
            ));
        }
        let (found, notes) = stress::read_records_noting(&path).into_diagnostic()?;
        for n in notes {
            eprintln!("warning: {n}");
        }
        records.extend(found);
    }
    let out = a.out.unwrap_or_else(|| a.dirs[0].clone());
    std::fs::create_dir_all(&out).into_diagnostic()?;
    let summary = write_summary(&out, &records)?;
    out!("{summary}")?;
    outln!("wrote {}/summary.json", out.display())?;
    Ok(ExitCode::SUCCESS)
}
