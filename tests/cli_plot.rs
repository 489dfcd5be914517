//! `clearance plot`, `compare` and `view` from the command line: files written, and
//! bad input named with exit status 2.

mod common;

use common::clearance;

#[test]
fn run_then_plot_and_view() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = clearance(&[
        "run",
        "worlds/crossing.toml",
        "--out",
        d,
        "--set",
        "sim.duration=1.0",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = clearance(&["plot", d, "--format", "png"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("fig7_clearance.png").exists());
    let page = dir.path().join("page.html");
    let o = clearance(&["view", d, "-o", page.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("\"world\":\"crossing\"") && html.contains("WebGLRenderer"));
}

#[test]
fn missing_outputs_and_bad_flags_are_exit_2() {
    let o = clearance(&["plot", "/nonexistent-run"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent-run/trace.csv: cannot read"));
    let o = clearance(&["view", "/nonexistent-run"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected the outputs of `clearance run`"));
    let o = clearance(&[
        "compare",
        "worlds/paper_circle.toml",
        "--schemes",
        "inequality,fast",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown scheme 'fast'"));
}

#[test]
fn every_output_works_the_same_on_the_kinematic_engine() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("run");
    let d = d.to_str().unwrap();
    let o = clearance(&[
        "run",
        "worlds/thrown.toml",
        "--out",
        d,
        "--set",
        "sim.engine=kinematic",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("engine kinematic"));
    let summary = std::fs::read_to_string(dir.path().join("run/summary.json")).unwrap();
    assert!(summary.contains("\"engine\": \"kinematic\""), "{summary}");
    let o = clearance(&["plot", d]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("run/fig8_joint_rates.svg").exists());
    let page = dir.path().join("page.html");
    let o = clearance(&["view", d, "-o", page.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = dir.path().join("stress");
    let o = clearance(&[
        "stress",
        "worlds/stress_moving.toml",
        "--runs",
        "4",
        "--out",
        s.to_str().unwrap(),
        "--set",
        "sim.engine=kinematic",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let runs = std::fs::read_to_string(s.join("runs.jsonl")).unwrap();
    assert_eq!(runs.lines().count(), 4);
    assert!(runs.lines().all(|l| l.contains("\"ok\":true")), "{runs}");
    let o = clearance(&[
        "compare",
        "worlds/crossing.toml",
        "--schemes",
        "inequality,none",
        "--engines",
        "rapier,kinematic",
        "--set",
        "sim.duration=2.0",
        "--out",
        dir.path().join("cmp").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = String::from_utf8_lossy(&o.stdout);
    for row in [
        "| inequality | rapier |",
        "| inequality | kinematic |",
        "| none | rapier |",
        "| none | kinematic |",
    ] {
        assert!(md.contains(row), "{md}");
    }
    assert!(dir.path().join("cmp/none-kinematic/trace.csv").exists());
}

#[test]
fn view_and_plot_without_or_with_a_bad_events_jsonl() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = clearance(&[
        "run",
        "worlds/crossing.toml",
        "--out",
        d,
        "--set",
        "sim.duration=0.5",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let events = dir.path().join("events.jsonl");
    let page = dir.path().join("page.html");
    let p = page.to_str().unwrap();
    let o = clearance(&["view", d, "-o", p]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let n = std::fs::read_to_string(&events).unwrap().lines().count();
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("{n} events")));
    // an old run folder: no events.jsonl, and (older still than events) no run.json
    std::fs::remove_file(&events).unwrap();
    std::fs::remove_file(dir.path().join("run.json")).unwrap();
    let o = clearance(&["view", d, "-o", p]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no run.json"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("no events.jsonl: no timeline marks"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(
        std::fs::read_to_string(&page)
            .unwrap()
            .contains("\"events\":null")
    );
    let o = clearance(&["plot", d]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // a malformed one: file and line, exit 2
    std::fs::write(
        &events,
        "{\"time\": 0.0, \"kind\": \"diverged\"}\nnot json\n",
    )
    .unwrap();
    for args in [&["view", d, "-o", p][..], &["plot", d][..]] {
        let o = clearance(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(&format!("{}:2: not an event", events.display())),
            "{args:?}: {err}"
        );
    }
}
