//! `clearance stress` and `stress-report` from the command line: outputs, shards,
//! resume, emitted worlds, and bad input.

mod common;

use common::{clearance, clearance_env};
use std::path::Path;

fn lines(p: &Path) -> usize {
    std::fs::read_to_string(p).unwrap().lines().count()
}

#[test]
fn shards_resume_and_report_merge() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let world = "worlds/stress_moving.toml";
    for (shard, out) in [("0/2", &a), ("1/2", &b)] {
        let o = clearance(&[
            "stress",
            world,
            "--runs",
            "6",
            "--jobs",
            "2",
            "--shard",
            shard,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(lines(&out.join("runs.jsonl")), 3);
        assert!(out.join("summary.json").exists());
    }
    // re-running into the same directory needs --resume; resuming a finished sweep adds nothing
    let o = clearance(&[
        "stress",
        world,
        "--runs",
        "6",
        "--shard",
        "0/2",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = clearance(&[
        "stress",
        world,
        "--runs",
        "6",
        "--shard",
        "0/2",
        "--resume",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(lines(&a.join("runs.jsonl")), 3);
    let merged = dir.path().join("merged");
    let o = clearance(&[
        "stress-report",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(merged.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["records"], 6);
    assert_eq!(s["overall"]["runs"], 6);
}

#[test]
fn an_emitted_world_checks_and_runs() {
    // Outside the checkout, and in a folder under it (there the paths are relative to
    // the emitted file, so the folder moves with the robot files; package paths too).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (away, local) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir_in(root.join("target")).unwrap(),
    );
    for dir in [away.path(), local.path()] {
        let o = clearance(&[
            "stress",
            "worlds/stress_fast.toml",
            "--emit-world",
            "5002",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let emitted = dir.join("stress_fast_seed5002.toml");
        let text = std::fs::read_to_string(&emitted).unwrap();
        assert!(!text.contains("[stress]") && text.contains("[[obstacle]]"));
        let o = clearance(&["check", emitted.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        if dir == local.path() {
            assert!(text.contains("urdf = \"../../urdf/pa10.urdf\""), "{text}");
        }
    }
}

#[test]
fn bad_stress_input_is_exit_2_with_a_message() {
    let o = clearance(&["stress", "worlds/paper_circle.toml", "--runs", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no [stress] table"));
    let o = clearance(&["stress", "worlds/stress_moving.toml", "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected K/M with 0 ≤ K < M"));
    let o = clearance(&[
        "stress",
        "worlds/stress_moving.toml",
        "--shard",
        "1/2",
        "--shard-count",
        "4",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("--shard-count gives the count to --shard auto")
    );
    let o = clearance(&["stress-report", "/nonexistent-dir"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no runs.jsonl"));
    let o = clearance(&["stress-report", "/nonexistent-dir", "/nonexistent-dir2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot tell which sweep wrote it"));
}

fn records(p: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn variants_run_the_same_seeds_and_the_paired_table_counts_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = clearance(&[
        "stress",
        "worlds/stress_fast.toml",
        "--runs",
        "12",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--vary",
        "controller.scheme=inequality,none",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let base = records(&out.join("scheme-inequality/runs.jsonl"));
    let none = records(&out.join("scheme-none/runs.jsonl"));
    let by_seed = |r: &[serde_json::Value]| {
        let mut m: Vec<(u64, String, bool)> = r
            .iter()
            .map(|x| {
                (
                    x["seed"].as_u64().unwrap(),
                    x["params"].to_string(),
                    x["collision_free"].as_bool().unwrap(),
                )
            })
            .collect();
        m.sort();
        m
    };
    let (b, n) = (by_seed(&base), by_seed(&none));
    assert_eq!(b.len(), 12);
    // The same seeds draw the same scenarios under every variant.
    let scen = |m: &[(u64, String, bool)]| m.iter().map(|x| (x.0, x.1.clone())).collect::<Vec<_>>();
    assert_eq!(scen(&b), scen(&n));
    // The paired counts, recounted here from the two runs.jsonl files.
    let (mut both, mut only_b, mut only_n) = (0, 0, 0);
    for (x, y) in b.iter().zip(&n) {
        match (!x.2, !y.2) {
            (true, true) => both += 1,
            (true, false) => only_b += 1,
            (false, true) => only_n += 1,
            _ => {}
        }
    }
    assert!(
        only_n > 0,
        "without avoidance some of stress_fast's seeds collide"
    );
    let c = json(&out.join("comparison.json"));
    let p = &c["paired"][0];
    assert_eq!(c["baseline"], "scheme-inequality");
    assert_eq!(p["variant"], "scheme-none");
    assert_eq!(
        (
            p["both"].as_u64(),
            p["only_baseline"].as_u64(),
            p["only_variant"].as_u64()
        ),
        (Some(both), Some(only_b), Some(only_n))
    );
    assert_eq!(p["seeds"], 12);
    let collisions = n.iter().filter(|x| !x.2).count() as u64;
    assert_eq!(
        c["variants"][1]["overall"]["collisions"].as_u64(),
        Some(collisions)
    );
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    assert!(md.contains("| scheme-none | 12 |"), "{md}");
    let svg = std::fs::read_to_string(out.join("comparison.svg")).unwrap();
    assert!(svg.contains("scheme-inequality") && svg.contains("scheme-none"));
    assert!(out.join("comparison.png").exists());
    // A --vary sweep merges per variant, and refuses a folder of another sweep.
    let merged = dir.path().join("merged");
    let o = clearance(&[
        "stress-report",
        out.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(json(&merged.join("comparison.json"))["paired"], c["paired"]);
}

#[test]
fn shard_auto_takes_the_schedulers_index() {
    let dir = tempfile::tempdir().unwrap();
    let first = 5000u64; // stress_fast's stress.seed
    for (name, env, extra) in [
        (
            "slurm",
            vec![
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
            ],
            vec![],
        ),
        (
            "k8s",
            vec![("JOB_COMPLETION_INDEX", "1")],
            vec!["--shard-count", "3"],
        ),
    ] {
        let out = dir.path().join(name);
        let mut args = vec![
            "stress",
            "worlds/stress_fast.toml",
            "--runs",
            "9",
            "--shard",
            "auto",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = clearance_env(&args, &env);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let mut seeds: Vec<u64> = records(&out.join("runs.jsonl"))
            .iter()
            .map(|r| r["seed"].as_u64().unwrap())
            .collect();
        seeds.sort();
        // Index 1 of 3: the seeds ≡ 1 (mod 3).
        assert_eq!(seeds, [first + 2, first + 5, first + 8], "{name}");
    }
    let o = clearance(&[
        "stress",
        "worlds/stress_fast.toml",
        "--runs",
        "3",
        "--shard",
        "auto",
        "--out",
        dir.path().join("none").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no scheduler found"));
}

#[test]
fn stress_report_refuses_to_merge_different_sweeps() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = |name: &str, world: &str, sets: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            "stress",
            world,
            "--runs",
            "2",
            "--out",
            out.to_str().unwrap(),
        ];
        for s in sets {
            args.extend(["--set", s]);
        }
        let o = clearance(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let a = sweep("a", "worlds/stress_fast.toml", &[]);
    let b = sweep(
        "b",
        "worlds/stress_fast.toml",
        &["controller.scheme=\"sign\""],
    );
    let c = sweep("c", "worlds/stress_moving.toml", &[]);
    let d = sweep("d", "worlds/stress_fast.toml", &[]);
    // Another build: the code version differs.
    let id = d.join("sweep.json");
    let text = std::fs::read_to_string(&id).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["code"] = "0.0.0+another".into();
    std::fs::write(&id, v.to_string()).unwrap();
    // A benchmark set: different worlds, distinct seeds, combined on request.
    let merged = dir.path().join("combined");
    let o = clearance(&[
        "stress-report",
        a.to_str().unwrap(),
        c.to_str().unwrap(),
        "--combine-worlds",
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(json(&merged.join("summary.json"))["records"], 4);
    // ... but never two worlds' draws of one seed.
    let a2 = sweep("a2", "worlds/stress_fast.toml", &["stress.seed=5000"]);
    let e = sweep("e", "worlds/bench/medium.toml", &["stress.seed=5000"]);
    let o = clearance(&[
        "stress-report",
        a2.to_str().unwrap(),
        e.to_str().unwrap(),
        "--combine-worlds",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let flat = String::from_utf8_lossy(&o.stderr).replace('│', " ");
    let flat = flat.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(flat.contains("is in both"), "{flat}");
    for (other, field) in [(&b, "sets"), (&c, "world"), (&d, "code")] {
        let o = clearance(&[
            "stress-report",
            a.to_str().unwrap(),
            other.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{field}");
        // miette wraps long lines behind a │ gutter: compare the words.
        let e = String::from_utf8_lossy(&o.stderr).replace('│', " ");
        let flat = e.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            flat.contains(&format!("their {field} differs")),
            "{field}: {flat}"
        );
    }
}
