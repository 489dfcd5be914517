//! The run's story (events.jsonl, `clearance explain`), checked against the trace of the
//! same run: margin entries, safe-action changes and contacts at the steps trace.csv shows.

use clearance::run::{Event, EventLog, What};
use std::path::{Path, PathBuf};

mod common;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clearance-story-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The exit code and the stdout and stderr text of `clearance args`.
fn clearance(args: &[&str]) -> (i32, String) {
    let out = common::clearance(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr),
    )
}

struct TraceRow {
    time: f64,
    closest: f64,
    safe_action: String,
    contacts: String,
}

fn trace(dir: &Path) -> Vec<TraceRow> {
    let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let clear: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("clearance_"))
        .map(|(i, _)| i)
        .collect();
    let (t, a, c) = (col("time"), col("safe_action"), col("contacts"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            TraceRow {
                time: f[t].parse().unwrap(),
                closest: clear
                    .iter()
                    .map(|&i| f[i].parse::<f64>().unwrap())
                    .fold(f64::INFINITY, f64::min),
                safe_action: f[a].to_string(),
                contacts: f[c].to_string(),
            }
        })
        .collect()
}

#[test]
fn explain_on_a_collided_stress_seed_tells_margin_safe_actions_and_contact_in_trace_order() {
    let dir = scratch("sweep");
    let sweep = dir.join("sweep");
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/stress_fast.toml");
    let (code, text) = clearance(&[
        "stress",
        world,
        "--runs",
        "1",
        "--out",
        sweep.to_str().unwrap(),
        "--set",
        "sim.engine=kinematic",
    ]);
    assert_eq!(code, 0, "{text}");
    // seed 5000 (the world's first) collides after infeasible steps and safe actions
    let (code, text) = clearance(&[
        "explain",
        sweep.to_str().unwrap(),
        "--seed",
        "5000",
        "--max",
        "100000",
    ]);
    assert_eq!(code, 0, "{text}");
    let run = sweep.join("seed-5000");
    let events: Vec<Event> =
        EventLog::parse(&std::fs::read_to_string(run.join("events.jsonl")).unwrap()).unwrap();
    let rows = trace(&run);
    // the re-run is the sweep's run: the same record figures
    let rec = clearance::stress::read_records(&sweep.join("runs.jsonl")).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(rec[0].seed, 5000);
    assert_eq!(
        rec[0].min_clearance.unwrap(),
        summary["min_clearance"]["overall"].as_f64().unwrap()
    );
    assert_eq!(
        rec[0].outcome.unwrap().name(),
        summary["outcome"].as_str().unwrap()
    );
    let margin = 0.05;
    // the first margin entry: the first trace row with an obstacle inside the margin
    let first_in = rows.iter().find(|r| r.closest < margin).unwrap().time;
    let first_enter = events
        .iter()
        .find(|e| matches!(e.what, What::MarginEnter { .. }))
        .unwrap();
    assert!(
        (first_enter.time - first_in).abs() < 1e-9,
        "{} vs {first_in}",
        first_enter.time
    );
    // every safe-action change of the trace, in order, and no other
    let mut changes = Vec::new();
    let mut prev = "none".to_string();
    for r in rows.iter().skip(1) {
        if r.safe_action != prev {
            changes.push((r.time, prev.clone(), r.safe_action.clone()));
            prev = r.safe_action.clone();
        }
    }
    let told: Vec<(f64, String, String)> = events
        .iter()
        .filter_map(|e| match &e.what {
            What::SafeAction { from, to } => Some((e.time, from.clone(), to.clone())),
            _ => None,
        })
        .collect();
    assert!(!changes.is_empty(), "seed 5000 takes safe actions");
    assert_eq!(told.len(), changes.len());
    for (a, b) in told.iter().zip(&changes) {
        assert!(
            (a.0 - b.0).abs() < 1e-9 && a.1 == b.1 && a.2 == b.2,
            "{a:?} vs {b:?}"
        );
    }
    // the first contact: the first trace row with one, same link and obstacle
    let touch = rows
        .iter()
        .find(|r| !r.contacts.is_empty())
        .expect("seed 5000 collides");
    let begin = events
        .iter()
        .find(|e| matches!(e.what, What::ContactBegin { .. }))
        .unwrap();
    assert!((begin.time - touch.time).abs() < 1e-9);
    if let What::ContactBegin { link, obstacle, .. } = &begin.what {
        assert!(
            touch.contacts.starts_with(&format!("{link}/"))
                && touch.contacts.contains(&format!(":{obstacle}")),
            "{} vs {link} {obstacle}",
            touch.contacts
        );
    }
    // the printed story names them in that order
    let pos = |needle: &str| {
        text.find(needle)
            .unwrap_or_else(|| panic!("'{needle}' in {text}"))
    };
    assert!(pos("enters the margin") < pos("safe action none →"));
    assert!(pos("safe action none →") < pos("CONTACT"));
    assert!(text.contains("COLLIDED"), "{text}");
}

#[test]
fn explain_reads_a_finished_run_and_names_a_missing_or_bad_file() {
    let dir = scratch("run");
    let out = dir.join("crossing");
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml");
    let (code, text) = clearance(&["run", world, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    let (code, text) = clearance(&["explain", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("collision free, task kept"), "{text}");
    assert!(text.contains("crosser enters the margin"), "{text}");
    std::fs::write(
        out.join("events.jsonl"),
        "{\"time\": 1.0, \"kind\": \"nonsense\"}\n",
    )
    .unwrap();
    let (code, text) = clearance(&["explain", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("events.jsonl:1"), "{text}");
    let (code, text) = clearance(&["explain", dir.join("nowhere").to_str().unwrap()]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("summary.json"), "{text}");
}
