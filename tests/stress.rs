//! Stress runs: the capability claim of `stress_moving`, determinism, resume, failure
//! isolation, and emitted worlds.

use clearance::stress::{self, RunRecord, SeedPlan};
use clearance::world::World;
use std::collections::BTreeMap;

fn base(name: &str) -> World {
    World::load(format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// A record without its wall time (which differs run to run).
fn key(r: &RunRecord) -> String {
    let mut r = r.clone();
    r.wall_time = 0.0;
    r.control_time_us = Default::default();
    r.measure_time_us = Default::default();
    serde_json::to_string(&r).unwrap()
}

#[test]
fn stress_moving_within_capability_is_collision_free_on_60_seeds() {
    // The [stress] table of stress_moving says what "within capability" means.
    let w = base("stress_moving");
    let first = w.stress.as_ref().unwrap().seed;
    let mut infeasible_runs = 0;
    for seed in first..first + 60 {
        let r = stress::run_seed(&w, seed);
        assert!(r.ok, "seed {seed}: {:?}", r.error);
        assert!(r.collision_free, "seed {seed}: {:?}", r.first_contact);
        infeasible_runs += usize::from(r.infeasible_steps > 0);
    }
    eprintln!("{infeasible_runs} of 60 runs had infeasible steps");
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let w = base("stress_fast");
    let seed = w.stress.as_ref().unwrap().seed + 3;
    assert_eq!(
        key(&stress::run_seed(&w, seed)),
        key(&stress::run_seed(&w, seed))
    );
}

#[test]
fn an_emitted_world_reruns_alone_to_the_same_result() {
    let w = base("stress_moving");
    let spec = w.stress.clone().unwrap();
    let seed = spec.seed + 7;
    let sc = stress::scenario(&w, &spec, seed).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("emitted.toml");
    std::fs::write(&path, &sc.text).unwrap();
    let alone = clearance::run::run(&World::load(&path).unwrap(), None).unwrap();
    let r = stress::run_seed(&w, seed);
    assert_eq!(alone.collision_free, r.collision_free);
    assert_eq!(Some(alone.min_clearance.overall), r.min_clearance);
    assert_eq!(Some(alone.max_tracking_error), r.max_tracking_error);
}

#[test]
fn an_interrupted_and_resumed_sweep_equals_an_uninterrupted_one() {
    let w = base("stress_moving");
    let plan = SeedPlan {
        first: 1000,
        runs: 12,
        shard: (0, 1),
    };
    let seeds = plan.seeds();
    let run = |s: u64| stress::run_seed(&w, s);
    let none = |_: usize, _: usize, _: usize| {};
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.jsonl");
    stress::sweep(&seeds, 2, &whole, &run, &none).unwrap();
    // interrupted after 5 runs, with a torn half line at the end
    let parts = dir.path().join("parts.jsonl");
    stress::sweep(&seeds[..5], 2, &parts, &run, &none).unwrap();
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&parts)
        .unwrap();
    std::io::Write::write_all(&mut f, b"{\"seed\": 10").unwrap();
    drop(f);
    let done = stress::done_seeds(&parts).unwrap();
    assert_eq!(done.len(), 5);
    let rest: Vec<u64> = seeds
        .iter()
        .copied()
        .filter(|s| !done.contains(s))
        .collect();
    stress::sweep(&rest, 2, &parts, &run, &none).unwrap();
    let set = |p: &std::path::Path| {
        stress::read_records(p)
            .unwrap()
            .iter()
            .map(|r| (r.seed, key(r)))
            .collect::<BTreeMap<_, _>>()
    };
    assert_eq!(set(&whole).len(), 12);
    assert_eq!(set(&whole), set(&parts));
}

#[test]
fn a_failing_run_is_recorded_and_the_sweep_goes_on() {
    let w = base("stress_moving");
    let seeds: Vec<u64> = (1000..1008).collect();
    let run = |s: u64| {
        if s == 1003 {
            panic!("made to fail");
        }
        stress::run_seed(&w, s)
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.jsonl");
    stress::sweep(&seeds, 2, &out, &run, &|_, _, _| {}).unwrap();
    let records = stress::read_records(&out).unwrap();
    assert_eq!(records.len(), 8);
    let failed: Vec<_> = records.iter().filter(|r| !r.ok).collect();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0].seed, 1003);
    assert!(failed[0].error.as_deref().unwrap().contains("made to fail"));
    let summary = stress::summarize(&records);
    assert_eq!(summary.overall.runs, 7);
    assert_eq!(summary.failed.len(), 1);
}

#[test]
fn shards_partition_the_seeds() {
    let all: Vec<u64> = (0..3)
        .flat_map(|k| {
            SeedPlan {
                first: 10,
                runs: 20,
                shard: (k, 3),
            }
            .seeds()
        })
        .collect();
    let mut sorted = all.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, (10..30).collect::<Vec<_>>());
}

#[test]
fn wilson_interval_brackets_the_rate() {
    let (lo, hi) = stress::wilson(0, 100);
    assert_eq!(lo, 0.0);
    assert!((hi - 0.037).abs() < 1e-3, "{hi}");
    let (lo, hi) = stress::wilson(50, 100);
    assert!(lo < 0.5 && hi > 0.5 && (hi - lo - 0.19).abs() < 0.01);
}

#[test]
fn a_drawn_scenario_is_exactly_its_emitted_world() {
    // Scenarios are built from the parsed base world without re-parsing; the text they
    // carry must load back into the very same world.
    for name in ["stress_moving", "stress_fast"] {
        let w = base(name);
        let spec = w.stress.clone().unwrap();
        for seed in spec.seed..spec.seed + 40 {
            let sc = stress::scenario(&w, &spec, seed).unwrap();
            let back = World::from_str_with(&sc.text, &w.file, &[]).unwrap();
            assert_eq!(back.name, sc.world.name, "{name} seed {seed}");
            assert_eq!(back.obstacles, sc.world.obstacles, "{name} seed {seed}");
            assert!(back.stress.is_none() && sc.world.stress.is_none());
            assert_eq!(back.controller, sc.world.controller);
            assert_eq!(back.sim, sc.world.sim);
        }
    }
}

#[test]
fn drawn_obstacles_and_names_never_clash_with_the_base_world() {
    // A base obstacle already named like the generator's, and a 64-character world
    // name: the scenarios still carry unique obstacle names and a plain world name, and
    // their text loads back.
    let path = format!("{}/worlds/stress_moving.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let long = "a".repeat(64);
    let text = text.replacen("name = \"stress_moving\"", &format!("name = \"{long}\""), 1)
        + "\n[[obstacle]]\nname = \"s0\"\nshape = { type = \"ball\", radius = 0.02 }\nposition = [2.0, 2.0, 2.0]\nbody = \"fixed\"\n";
    let w = World::from_str_with(&text, std::path::Path::new(&path), &[]).unwrap();
    let spec = w.stress.clone().unwrap();
    for seed in spec.seed..spec.seed + 20 {
        let sc = stress::scenario(&w, &spec, seed).unwrap();
        let names: std::collections::BTreeSet<&str> =
            sc.world.obstacles.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(
            names.len(),
            sc.world.obstacles.len(),
            "seed {seed}: {names:?}"
        );
        assert!(sc.world.name.len() <= 64 && sc.world.name.ends_with(&format!("_seed{seed}")));
        let back = World::from_str_with(&sc.text, &w.file, &[]).unwrap();
        assert_eq!(back.obstacles, sc.world.obstacles);
        assert_eq!(back.name, sc.world.name);
    }
}

#[test]
fn the_benchmark_set_covers_three_speed_bands_and_every_kind() {
    use clearance::stress::{SPEED_BANDS, band_of};
    use clearance::world::{StressMotion, StressShape};
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/bench");
    let mut seeds = Vec::new();
    for (name, band) in [("slow", 0), ("medium", 1), ("fast", 2)] {
        let w = World::load(format!("{dir}/{name}.toml")).unwrap();
        let s = w.stress.as_ref().unwrap();
        let (lo, hi) = s.speed;
        assert_eq!(hi, SPEED_BANDS[band].2, "{name}: top of its band");
        assert!(
            lo >= SPEED_BANDS[band].1 && lo < hi,
            "{name}: bottom inside its band"
        );
        assert_eq!(s.obstacles, (1, 8), "{name}");
        for m in [
            StressMotion::Crossing,
            StressMotion::Orbit,
            StressMotion::Oscillation,
            StressMotion::Thrown,
        ] {
            assert!(s.motions.contains(&m), "{name}: {m:?}");
        }
        for k in [StressShape::Ball, StressShape::Capsule, StressShape::Cuboid] {
            assert!(s.shapes.contains(&k), "{name}: {k:?}");
        }
        seeds.push(s.seed);
        // Every drawn scenario's fastest obstacle lies in the band.
        for seed in s.seed..s.seed + 20 {
            let sc = clearance::stress::scenario(&w, s, seed).unwrap();
            assert_eq!(band_of(sc.params.max_speed), band, "{name} seed {seed}");
        }
    }
    // Each band draws its own seeds: the ranges of 10 000 runs each are disjoint.
    seeds.sort_unstable();
    assert!(seeds.windows(2).all(|w| w[1] >= w[0] + 10_000), "{seeds:?}");
}
