//! The verdicts beside the collision verdict: the task kept or abandoned (recounted from
//! trace.csv, not from the runner's own tally), the outcome classes of a sweep (recounted
//! from runs.jsonl), and the comparison figure's interval bars (read from the SVG).

use clearance::World;
use clearance::run::{Outcome, run_to_dir};
use clearance::stress::{RunRecord, compare, read_records, run_seed, summarize};
use std::path::PathBuf;

mod common;

use common::world;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clearance-verdicts-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (time, tracking_error) of every step row of a trace.csv (the t = 0 start row left out).
fn tracking_from_trace(dir: &std::path::Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, e, status) = (col("time"), col("tracking_error"), col("status"));
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[status] != "start")
        .map(|f| (f[t].parse().unwrap(), f[e].parse().unwrap()))
        .collect()
}

#[test]
fn a_world_that_trades_its_task_for_clearance_says_so_and_fails_task_kept() {
    for engine in ["rapier", "kinematic"] {
        let w = world("two_cubes", &[&format!("sim.engine={engine}")]);
        let dir = scratch(&format!("two_cubes-{engine}"));
        let s = run_to_dir(&w, &dir).unwrap();
        assert!(s.collision_free, "{engine}");
        assert_eq!(s.outcome, Outcome::AvoidedOffTask, "{engine}");
        // recount from the trace: steps beyond 10 mm, their time, the worst, the first
        let rows = tracking_from_trace(&dir);
        let tol = s.task.tolerance;
        assert_eq!(tol, 0.01, "the documented default");
        let off: Vec<&(f64, f64)> = rows.iter().filter(|(_, e)| *e > tol).collect();
        assert!(!off.is_empty(), "{engine}: two_cubes leaves its task");
        assert!(!s.task.kept);
        let dt = w.sim.dt;
        assert!(
            (s.task.time_off - off.len() as f64 * dt).abs() < 1e-9,
            "{engine}"
        );
        // trace.csv prints 10 significant digits
        let worst = rows.iter().map(|r| r.1).fold(0.0, f64::max);
        assert!((s.task.worst_position_error - worst).abs() < 1e-9 * worst.max(1.0));
        assert!((s.task.first_off.unwrap() - off[0].0).abs() < 1e-9);
        // the longest stretch of consecutive off steps
        let (mut run, mut longest, mut prev) = (0, 0, None::<f64>);
        for (t, e) in &rows {
            if *e > tol {
                run = if prev.is_some_and(|p| (t - p - dt).abs() < 1e-9) {
                    run + 1
                } else {
                    1
                };
                prev = Some(*t);
                longest = longest.max(run);
            } else {
                prev = None;
                run = 0;
            }
        }
        assert!(
            (s.task.longest_off - longest as f64 * dt).abs() < 1e-9,
            "{engine}"
        );
        // the world states it; saying the opposite fails the run
        assert!(s.passed(), "two_cubes expects task_kept = false");
        let strict = world(
            "two_cubes",
            &[&format!("sim.engine={engine}"), "expect.task_kept=true"],
        );
        let s2 = clearance::run::run(&strict, None).unwrap();
        assert!(!s2.passed());
        let e = s2
            .expectations
            .iter()
            .find(|e| e.name == "task_kept")
            .unwrap();
        assert!(!e.pass);
        // a tolerance above the worst deviation keeps it
        let loose = world(
            "two_cubes",
            &[&format!("sim.engine={engine}"), "task.tolerance=0.05"],
        );
        let s3 = clearance::run::run(&loose, None).unwrap();
        assert!(s3.task.kept && s3.outcome == Outcome::Avoided, "{engine}");
    }
}

#[test]
fn clearance_run_leads_with_both_verdicts_and_exits_1_when_task_kept_fails() {
    let dir = scratch("cli");
    let w = format!("{}/worlds/two_cubes.toml", env!("CARGO_MANIFEST_DIR"));
    let out = common::clearance(&[
        "run",
        &w,
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "sim.engine=kinematic",
        "--set",
        "expect.task_kept=true",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    let lead = text.lines().nth(2).unwrap();
    assert!(
        lead.contains("collision free, task ABANDONED for") && lead.contains("worst 11."),
        "{lead}"
    );
    assert!(lead.contains("avoided_off_task"), "{lead}");
    assert_eq!(out.status.code(), Some(1), "{text}");
    let crossing = format!("{}/worlds/crossing.toml", env!("CARGO_MANIFEST_DIR"));
    let kept = common::clearance(&[
        "run",
        &crossing,
        "--out",
        dir.join("crossing").to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&kept.stdout);
    assert!(
        text.lines()
            .nth(2)
            .unwrap()
            .contains("collision free, task kept (within 10.0 mm) — avoided"),
        "{text}"
    );
    assert_eq!(kept.status.code(), Some(0));
}

#[test]
fn judging_keys_are_checked_and_located() {
    for (set, what) in [
        ("task.tolerance=0", "task.tolerance"),
        ("task.tolerance=-1", "task.tolerance"),
        ("task.orientation_tolerance=0", "task.orientation_tolerance"),
        ("judge.engaged_distance=-0.1", "judge.engaged_distance"),
    ] {
        let err = World::load_with(
            format!("{}/worlds/crossing.toml", env!("CARGO_MANIFEST_DIR")),
            &[set.to_string()],
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains(what), "{set}: {err}");
    }
}

#[test]
fn a_sweeps_classes_sum_to_its_runs_and_its_engaged_rate_is_recounted_from_runs_jsonl() {
    let base = world("stress_fast", &["sim.engine=kinematic"]);
    let dir = scratch("sweep");
    let path = dir.join("runs.jsonl");
    let seeds: Vec<u64> = (0..200).collect();
    clearance::stress::sweep(&seeds, 2, &path, &|s| run_seed(&base, s), &|_, _, _| {}).unwrap();
    let records: Vec<RunRecord> = read_records(&path).unwrap();
    assert_eq!(records.len(), 200);
    let s = summarize(&records);
    let o = &s.overall.outcomes;
    let total: usize = o.classes.values().map(|c| c.runs).sum();
    assert_eq!(total, 200);
    assert_eq!(o.classes.len(), Outcome::ALL.len());
    // recount: engaged ⇔ the run's min clearance fell below the safety margin (the sweep
    // world guards no self pairs), contact ⇔ a flag of the record
    let margin = base.controller.params.safety_margin;
    assert!(!base.controller.self_collision);
    let engaged: Vec<&RunRecord> = records
        .iter()
        .filter(|r| r.min_clearance.unwrap() < margin)
        .collect();
    assert_eq!(o.engaged, engaged.len());
    assert!(
        o.engaged > 0 && o.engaged < 200,
        "some runs untested, some engaged"
    );
    let contacts = engaged
        .iter()
        .filter(|r| !r.collision_free || !r.self_collision_free || r.diverged)
        .count();
    assert_eq!(o.engaged_contact.runs, contacts);
    assert!((o.engaged_contact.rate - contacts as f64 / engaged.len() as f64).abs() < 1e-15);
    // an untested run has no contact; the two rates differ by the untested runs only
    let untested = o.count(Outcome::Untested);
    assert_eq!(untested, 200 - engaged.len());
    assert_eq!(s.overall.collisions, contacts);
    // every bin's classes sum to its runs
    for b in s.by_speed.iter().chain(&s.by_count) {
        let n: usize = b.outcomes.classes.values().map(|c| c.runs).sum();
        assert_eq!(n, b.runs, "{}", b.label);
    }
    // the comparison's figure draws an interval bar per band and rate, in each
    // variant's colour
    let unguarded = world(
        "stress_fast",
        &["sim.engine=kinematic", "controller.scheme=none"],
    );
    let none: Vec<RunRecord> = seeds
        .iter()
        .take(60)
        .map(|&s| run_seed(&unguarded, s))
        .collect();
    let mine: Vec<RunRecord> = records.iter().take(60).cloned().collect();
    let c = compare(&[
        ("inequality".into(), vec![], mine.clone()),
        ("none".into(), vec![], none),
    ]);
    let svg = dir.join("comparison.svg");
    clearance::report::plot::render(&c.chart(), &svg, clearance::report::plot::Format::Svg)
        .unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    for (i, v) in c.variants.iter().enumerate() {
        let colour = ["#1F77B4", "#FF7F0E"][i];
        let vertical = text
            .lines()
            .filter(|l| l.contains("<polyline") && l.to_uppercase().contains(colour))
            .filter(|l| {
                let pts: Vec<&str> = l
                    .split("points=\"")
                    .nth(1)
                    .unwrap()
                    .split('"')
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .collect();
                pts.len() == 2
                    && pts[0].split(',').next() == pts[1].split(',').next()
                    && pts[0] != pts[1]
            })
            .count();
        let bands = v.by_speed.len() + v.by_speed.iter().filter(|r| r.outcomes.engaged > 0).count();
        assert!(
            vertical >= bands,
            "{}: {vertical} vertical bars for {bands} intervals",
            v.name
        );
    }
}
