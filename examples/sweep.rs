//! A stress sweep from code: take a folder as `clearance stress` does (its lock and
//! sweep.json), draw and run seeded moving-obstacle scenarios of a world's `[stress]`
//! table on two threads, and summarize them into the folder — resumable, and mergeable
//! by `clearance stress-report`. `cargo run --release --example sweep [RUNS]`.

use clearance::World;
use clearance::stress::{
    SeedPlan, Shard, StressSummary, SweepIdentity, claim, pending, run_variant,
};
use std::error::Error;
use std::path::Path;

const WORLD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/stress_moving.toml");

/// Runs `runs` seeds of `world` (shortened to `duration` s) into `out` (its runs.jsonl,
/// summary.json and sweep.json); with `resume`, only the seeds not yet there.
fn sweep_world(
    runs: u64,
    duration: f64,
    out: &Path,
    resume: bool,
) -> Result<StressSummary, Box<dyn Error>> {
    let sets = [format!("sim.duration={duration}")];
    let base = World::load_with(WORLD, &sets)?;
    let spec = base
        .stress
        .as_ref()
        .ok_or("the world has no [stress] table")?;
    let plan = SeedPlan::new(spec.seed, runs, Shard::WHOLE)?;
    let identity = SweepIdentity::new(&base, Path::new(WORLD), &sets, &[], &plan);
    // Held until the end: another process sweeping into `out` meanwhile is refused.
    let folder = claim(out, &identity, resume)?;
    let (seeds, done) = pending(&plan, out)?;
    eprintln!("{} seeds to run, {done} already done", seeds.len());
    let v = run_variant(
        &base,
        &seeds,
        folder.lock.dir(),
        2,
        &|done, total, collisions| eprint!("\r{done}/{total} runs, {collisions} collisions"),
    )?;
    eprintln!();
    Ok(v.summary)
}

fn main() -> Result<(), Box<dyn Error>> {
    let runs = std::env::args().nth(1).map_or(Ok(20), |a| a.parse())?;
    let out = std::env::temp_dir().join("clearance-sweep-example");
    std::fs::remove_dir_all(&out).ok();
    let s = sweep_world(runs, 5.0, &out, false)?;
    let b = &s.overall;
    println!(
        "{} runs: {} collisions ({:.1}–{:.1} % at 95 %), records in {}",
        b.runs,
        b.collisions,
        100.0 * b.collision_ci95.0,
        100.0 * b.collision_ci95.1,
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clearance::stress::read_records;

    #[test]
    fn every_seed_is_recorded_and_counted() {
        let out = std::env::temp_dir().join(format!("clearance-sweep-test-{}", std::process::id()));
        std::fs::remove_dir_all(&out).ok();
        let s = sweep_world(6, 1.0, &out, false).unwrap();
        let records = read_records(&out.join("runs.jsonl")).unwrap();
        let mut seeds: Vec<u64> = records.iter().map(|r| r.seed).collect();
        seeds.sort_unstable();
        let first = World::load(WORLD).unwrap().stress.unwrap().seed;
        assert_eq!(seeds, (first..first + 6).collect::<Vec<_>>());
        assert!(records.iter().all(|r| r.ok), "{records:?}");
        let collisions = records.iter().filter(|r| !r.collision_free).count();
        assert_eq!((s.overall.runs, s.overall.collisions), (6, collisions));
        // The folder is a sweep's: a second sweep into it is refused, a resume adds nothing.
        let again = sweep_world(6, 1.0, &out, false).unwrap_err().to_string();
        assert!(again.contains("pass --resume"), "{again}");
        let resumed = sweep_world(6, 1.0, &out, true).unwrap();
        assert_eq!(resumed.overall.runs, 6);
        assert_eq!(read_records(&out.join("runs.jsonl")).unwrap().len(), 6);
        std::fs::remove_dir_all(&out).ok();
    }
}
