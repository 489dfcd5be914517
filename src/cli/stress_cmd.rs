//! `clearance stress WORLD --runs N [--vary KEY=V1,V2 ...]` and `clearance stress-report
//! DIR...`.

use clearance::report::plot::{Format, render};
use clearance::stress::{self, RunRecord, SeedPlan, Variant};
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

fn parse_shard(s: &str, count: Option<u64>) -> Result<(u64, u64)> {
    if s == "auto" {
        return stress::shard_from_env(|k| std::env::var(k).ok(), count)
            .map_err(|e| miette!("{e}"));
    }
    let parsed = s
        .split_once('/')
        .and_then(|(k, m)| Some((k.trim().parse::<u64>().ok()?, m.trim().parse::<u64>().ok()?)))
        .filter(|(k, m)| *m > 0 && k < m);
    parsed.ok_or_else(|| miette!("--shard '{s}': expected K/M with 0 ≤ K < M, e.g. 0/4, or auto"))
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let json = serde_json::to_string_pretty(value).into_diagnostic()?;
    clearance::run::write_atomic(path, json + "\n")
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", path.display()))
}

fn write_summary(dir: &Path, records: &[RunRecord]) -> Result<stress::StressSummary> {
    let summary = stress::summarize(records);
    write_json(&dir.join("summary.json"), &summary)?;
    Ok(summary)
}

/// The fields of sweep.json that shards of one sweep share (the shard differs).
const SWEEP_FIELDS: [&str; 6] = ["world", "sets", "vary", "runs", "code", "world_text"];

/// FNV-1a of a text: a stable fingerprint of the world a sweep ran.
fn fingerprint(text: &str) -> String {
    let h = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{h:016x}")
}

/// What a sweep is, written to DIR/sweep.json: a resumed sweep, and the shards a report
/// merges, must be the same one — the world (its path, and its text after `--set`), the
/// overrides, the seeds (`--runs`), the code — and each shard says which it is.
fn identity(
    world: &World,
    file: &Path,
    sets: &[String],
    vary: &[String],
    runs: u64,
    shard: (u64, u64),
) -> serde_json::Value {
    serde_json::json!({
        "world": std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf()),
        "world_text": fingerprint(&world.source),
        "sets": sets,
        "vary": vary,
        "runs": runs,
        "shard": [shard.0, shard.1],
        "code": stress::CODE_VERSION,
    })
}

/// The first sweep.json field in which two identities differ, if any.
fn differing<'a>(
    a: &serde_json::Value,
    b: &serde_json::Value,
    fields: &[&'a str],
) -> Option<&'a str> {
    fields.iter().find(|k| a.get(**k) != b.get(**k)).copied()
}

/// DIR/sweep.json as written by [`identity`].
pub(super) fn read_identity(dir: &Path) -> Result<serde_json::Value> {
    let path = dir.join("sweep.json");
    let text = clearance::input::read_text(&path, clearance::input::MAX_SUMMARY_BYTES)
        .into_diagnostic()
        .wrap_err_with(|| {
            format!(
                "{}: cannot tell which sweep wrote it (no readable sweep.json)",
                dir.display()
            )
        })?;
    serde_json::from_str(&text)
        .into_diagnostic()
        .wrap_err_with(|| format!("{}: not a sweep description", path.display()))
}

/// Writes `identity` to DIR/sweep.json, refusing a resume into another sweep's folder.
fn claim(dir: &Path, identity: &serde_json::Value, resume: bool) -> Result<()> {
    let runs_path = dir.join("runs.jsonl");
    if !resume && runs_path.exists() {
        return Err(miette!(
            "{} exists; pass --resume to continue that sweep, or choose another --out",
            runs_path.display()
        ));
    }
    let path = dir.join("sweep.json");
    if resume && path.exists() {
        let before = read_identity(dir).unwrap_or(serde_json::Value::Null);
        let mut fields = SWEEP_FIELDS.to_vec();
        fields.push("shard");
        if let Some(field) = differing(&before, identity, &fields) {
            return Err(miette!(
                "{} was written by another sweep (its {field} differs: {} vs {}); resume with the same world, --set, --vary, --runs and --shard and the same build, or choose another --out",
                path.display(),
                before.get(field).unwrap_or(&serde_json::Value::Null),
                identity.get(field).unwrap_or(&serde_json::Value::Null),
            ));
        }
    }
    clearance::run::write_atomic(&path, identity.to_string() + "\n")
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", path.display()))
}

/// Runs one variant's seeds into `dir` (resuming), and returns all its records.
fn sweep_variant(base: &World, plan: &SeedPlan, dir: &Path, jobs: usize) -> Result<Vec<RunRecord>> {
    let runs_path = dir.join("runs.jsonl");
    let done = stress::done_seeds(&runs_path).into_diagnostic()?;
    let seeds: Vec<u64> = plan
        .seeds()
        .into_iter()
        .filter(|s| !done.contains(s))
        .collect();
    eprintln!(
        "stress {}: {} seeds to run ({} already done), {jobs} jobs, into {}",
        base.name,
        seeds.len(),
        done.len(),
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
        &|seed| stress::run_seed(base, seed),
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
    let summary = write_summary(dir, &records)?;
    out!("{summary}")?;
    outln!(
        "{} runs in {wall:.1} s wall ({:.1} runs/s); wrote {}/summary.json",
        seeds.len(),
        seeds.len() as f64 / wall.max(1e-9),
        dir.display()
    )?;
    Ok(records)
}

/// Writes comparison.json, comparison.md and the collision-rate figure (SVG and PNG).
fn write_comparison(out: &Path, variants: &[(String, Vec<String>, Vec<RunRecord>)]) -> Result<()> {
    let c = stress::compare(variants);
    write_json(&out.join("comparison.json"), &c)?;
    let md = c.markdown();
    clearance::run::write_atomic(&out.join("comparison.md"), &md)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}/comparison.md", out.display()))?;
    for format in [Format::Svg, Format::Png] {
        let path = out.join(format!("comparison.{}", format.ext()));
        render(&c.chart(), &path, format).map_err(|e| miette!("{e}"))?;
    }
    out!("{md}")?;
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
    let shard = a
        .shard
        .as_deref()
        .map(|s| parse_shard(s, a.shard_count))
        .transpose()?
        .unwrap_or((0, 1));
    let variants = stress::variants(&a.vary).map_err(|e| miette!("{e}"))?;
    let load = |v: &Variant| -> Result<World> {
        let sets: Vec<String> = a.sets.iter().chain(&v.sets).cloned().collect();
        Ok(World::load_with(&a.world, &sets)?)
    };
    let first = load(&variants[0])?;
    let Some(spec) = first.stress.clone() else {
        return Err(miette!(
            "{}: no [stress] table; expected one describing the scenario family (see README)",
            a.world.display()
        ));
    };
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
        let sc = stress::scenario(&first, &spec, seed)?;
        let path = out.join(format!("{}_seed{seed}.toml", first.name));
        clearance::run::write_atomic(&path, sc.text_for(&out))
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
        claim(
            &out,
            &identity(&first, &a.world, &a.sets, &[], a.runs, shard),
            a.resume,
        )?;
        sweep_variant(&first, &plan, &out, jobs)?;
        return Ok(ExitCode::SUCCESS);
    }
    claim_top(
        &out,
        &identity(&first, &a.world, &a.sets, &a.vary, a.runs, shard),
        a.resume,
    )?;
    let mut all = Vec::new();
    for v in &variants {
        let world = load(v)?;
        let dir = out.join(&v.name);
        std::fs::create_dir_all(&dir)
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot create {}", dir.display()))?;
        let sets: Vec<String> = a.sets.iter().chain(&v.sets).cloned().collect();
        claim(
            &dir,
            &identity(&world, &a.world, &sets, &[], a.runs, shard),
            a.resume,
        )?;
        outln!("variant {} ({})", v.name, v.sets.join(" "))?;
        let records = sweep_variant(&world, &plan, &dir, jobs)?;
        all.push((v.name.clone(), v.sets.clone(), records));
    }
    write_comparison(&out, &all)?;
    Ok(ExitCode::SUCCESS)
}

/// The top folder of a --vary sweep: its sweep.json names the whole sweep.
fn claim_top(dir: &Path, identity: &serde_json::Value, resume: bool) -> Result<()> {
    let path = dir.join("sweep.json");
    if path.exists() {
        let before = read_identity(dir).unwrap_or(serde_json::Value::Null);
        if !resume || before != *identity {
            return Err(miette!(
                "{} holds another sweep ({before}); expected {identity}. Pass --resume to continue the same sweep, or choose another --out",
                path.display()
            ));
        }
    }
    clearance::run::write_atomic(&path, identity.to_string() + "\n")
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", path.display()))
}

/// Refuses to merge folders of different sweeps, naming the first field that differs
/// (the world too unless `combine_worlds`).
fn same_sweep(dirs: &[PathBuf], combine_worlds: bool) -> Result<serde_json::Value> {
    if let [only] = dirs
        && !only.join("sweep.json").exists()
    {
        // One folder, e.g. written from the library: nothing to merge it with.
        eprintln!(
            "warning: {}: no sweep.json; summarizing its records as one sweep",
            only.display()
        );
        return Ok(serde_json::Value::Null);
    }
    let first = read_identity(&dirs[0])?;
    let fields: Vec<&str> = SWEEP_FIELDS
        .into_iter()
        .filter(|f| !combine_worlds || !f.starts_with("world"))
        .collect();
    let mut shards: Vec<(String, serde_json::Value)> = Vec::new();
    for d in dirs {
        let other = read_identity(d)?;
        if let Some(field) = differing(&first, &other, &fields) {
            return Err(miette!(
                "{} and {} are different sweeps (their {field} differs: {} vs {}); expected shards of one sweep — same world, --set and --vary values and the same build",
                dirs[0].display(),
                d.display(),
                first.get(field).unwrap_or(&serde_json::Value::Null),
                other.get(field).unwrap_or(&serde_json::Value::Null),
            ));
        }
        let world = other.get("world").map_or(String::new(), |w| w.to_string());
        shards.push((world, other.get("shard").cloned().unwrap_or_default()));
    }
    // Shards of one world's sweep: say which of its M are missing or given twice.
    shards.sort_by_key(|(w, _)| w.clone());
    for group in shards.chunk_by(|a, b| a.0 == b.0) {
        let got: Vec<(u64, u64)> = group
            .iter()
            .filter_map(|(_, s)| serde_json::from_value(s.clone()).ok())
            .collect();
        let Some(&(_, m)) = got.first() else { continue };
        if m > stress::MAX_SHARDS {
            return Err(miette!(
                "a sweep.json among the folders gives a shard count of {m}; expected at most {}",
                stress::MAX_SHARDS
            ));
        }
        let mut seen = vec![0usize; m as usize];
        for &(k, mk) in &got {
            if mk != m || k >= m {
                return Err(miette!(
                    "shards {k}/{mk} and ?/{m} of one sweep cannot be merged; expected one --shard count"
                ));
            }
            seen[k as usize] += 1;
        }
        if let Some(k) = seen.iter().position(|&c| c > 1) {
            return Err(miette!(
                "shard {k}/{m} is given twice; pass each shard's folder once"
            ));
        }
        let missing: Vec<String> = seen
            .iter()
            .enumerate()
            .filter(|(_, c)| **c == 0)
            .map(|(k, _)| format!("{k}/{m}"))
            .collect();
        if !missing.is_empty() {
            eprintln!(
                "warning: merging {} of {m} shards; missing {}",
                m as usize - missing.len(),
                missing.join(", ")
            );
        }
    }
    Ok(first)
}

/// The records of `dirs`; with `distinct_seeds`, a seed found in two folders (two
/// worlds drawing it differently) is refused.
fn read_all(dirs: &[PathBuf], distinct_seeds: bool) -> Result<Vec<RunRecord>> {
    let mut records = Vec::new();
    let mut owner: std::collections::BTreeMap<u64, &Path> = Default::default();
    for d in dirs {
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
        if distinct_seeds {
            for r in &found {
                if let Some(other) = owner.insert(r.seed, d).filter(|o| *o != d.as_path()) {
                    return Err(miette!(
                        "seed {} is in both {} and {}; --combine-worlds needs worlds that draw distinct seeds (give each its own stress.seed range)",
                        r.seed,
                        other.display(),
                        d.display()
                    ));
                }
            }
        }
        records.extend(found);
    }
    Ok(records)
}

pub(crate) fn report(a: ReportArgs) -> Result<ExitCode> {
    let identity = same_sweep(&a.dirs, a.combine_worlds)?;
    let out = a
        .out
        .unwrap_or_else(|| a.dirs[0].parent().unwrap_or(Path::new(".")).join("merged"));
    std::fs::create_dir_all(&out).into_diagnostic()?;
    let vary: Vec<String> = identity
        .get("vary")
        .and_then(|v| serde_json::from_value(v.clone()).ok())
        .unwrap_or_default();
    if vary.is_empty() {
        let records = read_all(&a.dirs, a.combine_worlds)?;
        let summary = write_summary(&out, &records)?;
        out!("{summary}")?;
        outln!("wrote {}/summary.json", out.display())?;
        return Ok(ExitCode::SUCCESS);
    }
    // A --vary sweep: merge each variant's folders, then compare.
    let variants = stress::variants(&vary).map_err(|e| miette!("{e}"))?;
    let mut all = Vec::new();
    for v in &variants {
        let dirs: Vec<PathBuf> = a.dirs.iter().map(|d| d.join(&v.name)).collect();
        same_sweep(&dirs, a.combine_worlds)?;
        let records = read_all(&dirs, a.combine_worlds)?;
        let dir = out.join(&v.name);
        std::fs::create_dir_all(&dir).into_diagnostic()?;
        write_summary(&dir, &records)?;
        all.push((v.name.clone(), v.sets.clone(), records));
    }
    write_comparison(&out, &all)?;
    Ok(ExitCode::SUCCESS)
}
