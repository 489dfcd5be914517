//! `clearance stress` and `stress-report` from the command line: outputs, shards,
//! resume, emitted worlds, and bad input.

mod common;

use common::clearance;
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
    let dir = tempfile::tempdir().unwrap();
    let o = clearance(&[
        "stress",
        "worlds/stress_fast.toml",
        "--emit-world",
        "5002",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let emitted = dir.path().join("stress_fast_seed5002.toml");
    let text = std::fs::read_to_string(&emitted).unwrap();
    assert!(!text.contains("[stress]") && text.contains("[[obstacle]]"));
    let o = clearance(&["check", emitted.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn bad_stress_input_is_exit_2_with_a_message() {
    let o = clearance(&["stress", "worlds/paper_circle.toml", "--runs", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no [stress] table"));
    let o = clearance(&["stress", "worlds/stress_moving.toml", "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected K/M with 0 ≤ K < M"));
    let o = clearance(&["stress-report", "/nonexistent-dir"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no runs.jsonl"));
}
