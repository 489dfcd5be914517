//! A stress sweep from code: draw and run seeded moving-obstacle scenarios of a world's
//! `[stress]` table on two threads, then summarize them as `clearance stress` does.
//! `cargo run --release --example sweep [RUNS]`.

use clearance::World;
use clearance::stress::{SeedPlan, StressSummary, run_seed, summarize, sweep};
use std::error::Error;
use std::path::Path;

const WORLD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/stress_moving.toml");

/// Runs `runs` seeds of `world` (shortened to `duration` s), appending records to
/// `out/runs.jsonl`.
fn sweep_world(runs: u64, duration: f64, out: &Path) -> Result<StressSummary, Box<dyn Error>> {
    let base = World::load_with(WORLD, &[format!("sim.duration={duration}")])?;
    let spec = base
        .stress
        .as_ref()
        .ok_or("the world has no [stress] table")?;
    let plan = SeedPlan::new(spec.seed, runs, (0, 1))?;
    std::fs::create_dir_all(out)?;
    let records = sweep(
        &plan.seeds(),
        2,
        &out.join("runs.jsonl"),
        &|seed| run_seed(&base, seed),
        &|done, total, collisions| eprint!("\r{done}/{total} runs, {collisions} collisions"),
    )?;
    eprintln!();
    Ok(summarize(&records))
}

fn main() -> Result<(), Box<dyn Error>> {
    let runs = std::env::args().nth(1).map_or(Ok(20), |a| a.parse())?;
    let out = std::env::temp_dir().join("clearance-sweep-example");
    std::fs::remove_dir_all(&out).ok();
    let s = sweep_world(runs, 5.0, &out)?;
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
        let s = sweep_world(6, 1.0, &out).unwrap();
        let records = read_records(&out.join("runs.jsonl")).unwrap();
        let mut seeds: Vec<u64> = records.iter().map(|r| r.seed).collect();
        seeds.sort_unstable();
        let first = World::load(WORLD).unwrap().stress.unwrap().seed;
        assert_eq!(seeds, (first..first + 6).collect::<Vec<_>>());
        assert!(records.iter().all(|r| r.ok), "{records:?}");
        let collisions = records.iter().filter(|r| !r.collision_free).count();
        assert_eq!((s.overall.runs, s.overall.collisions), (6, collisions));
        std::fs::remove_dir_all(&out).ok();
    }
}
