//! One owner per output folder (issue #26, item 1): sweeps, resumes, reports and runs
//! into one folder refused while another holds it, naming the holder; stale locks and
//! partial files of dead processes cleaned; a run folder's files checked as one set by
//! plot, view and explain. And `--vary` checked whole before the first run (item 4),
//! stress-report's foreign seeds and own output folder, contradictory schedulers (6).

mod common;

use clearance::run::{FolderLock, Holder, LOCK_FILE, check_run_files};
use common::{clearance, clearance_env};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn err(o: &Output) -> String {
    // miette wraps long lines behind a │ gutter: compare the words.
    let e = String::from_utf8_lossy(&o.stderr).replace('│', " ");
    e.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn seeds(runs: &Path) -> Vec<u64> {
    std::fs::read_to_string(runs)
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["seed"]
                .as_u64()
                .unwrap()
        })
        .collect()
}

fn sweep_args<'a>(out: &'a str, runs: &'a str) -> Vec<&'a str> {
    vec![
        "stress",
        "worlds/stress_fast.toml",
        "--runs",
        runs,
        "--jobs",
        "1",
        "--set",
        "sim.duration=1.0",
        "--out",
        out,
    ]
}

/// A process id that is surely not running: a child that has exited.
fn dead_pid() -> u32 {
    let mut c = Command::new("true").spawn().unwrap();
    let pid = c.id();
    c.wait().unwrap();
    pid
}

#[test]
fn two_sweeps_started_together_on_one_folder_one_runs_the_other_is_refused() {
    for round in 0..5 {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("s");
        let o = out.to_str().unwrap();
        let (a, b) = (spawn(&sweep_args(o, "3")), spawn(&sweep_args(o, "3")));
        let outs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
        let ran: Vec<&Output> = outs.iter().filter(|o| o.status.success()).collect();
        assert_eq!(
            ran.len(),
            1,
            "round {round}: {:?}",
            outs.iter().map(err).collect::<Vec<_>>()
        );
        let refused = outs.iter().find(|o| !o.status.success()).unwrap();
        assert_eq!(
            refused.status.code(),
            Some(2),
            "round {round}: {}",
            err(refused)
        );
        let e = err(refused);
        // Refused by the lock while the other runs, or (had it already finished) by
        // its runs.jsonl: never a second sweep's records in the folder.
        assert!(
            (e.contains("the folder is in use by pid") && e.contains("started"))
                || e.contains("pass --resume"),
            "round {round}: {e}"
        );
        let mut s = seeds(&out.join("runs.jsonl"));
        s.sort_unstable();
        assert_eq!(s, [5000, 5001, 5002], "round {round}");
        // Released at the end: the lock file names no one.
        assert_eq!(std::fs::read_to_string(out.join(LOCK_FILE)).unwrap(), "");
    }
}

#[test]
fn a_held_folder_refuses_sweeps_resumes_reports_and_runs_naming_the_holder() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("s");
    let s = sweep.to_str().unwrap();
    let o = clearance(&sweep_args(s, "2"));
    assert!(o.status.success(), "{}", err(&o));
    let merged = dir.path().join("merged");
    let run = dir.path().join("run");
    let held = |folder: &Path, args: &[&str]| {
        let lock = FolderLock::acquire(folder).unwrap();
        let o = clearance(args);
        drop(lock);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", err(&o));
        let e = err(&o);
        let me = format!("in use by pid {} (", std::process::id());
        assert!(e.contains(&me) && e.contains("started 20"), "{args:?}: {e}");
        assert!(e.contains(folder.to_str().unwrap()), "{args:?}: {e}");
    };
    let mut resume = sweep_args(s, "2");
    resume.push("--resume");
    held(&sweep, &resume);
    held(
        &merged,
        &["stress-report", s, "--out", merged.to_str().unwrap()],
    );
    let run_args = [
        "run",
        "worlds/crossing.toml",
        "--set",
        "sim.duration=0.2",
        "--out",
        run.to_str().unwrap(),
    ];
    held(&run, &run_args);
    // Free again, each goes ahead.
    for args in [
        &resume[..],
        &["stress-report", s, "--out", merged.to_str().unwrap()],
        &run_args,
    ] {
        let o = clearance(args);
        assert!(o.status.success(), "{args:?}: {}", err(&o));
    }
    assert_eq!(seeds(&sweep.join("runs.jsonl")).len(), 2);
}

#[test]
fn concurrent_resumes_run_each_seed_once() {
    for round in 0..3 {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("s");
        let o = out.to_str().unwrap();
        let first = clearance(&sweep_args(o, "4"));
        assert!(first.status.success(), "{}", err(&first));
        // Interrupted after its first record.
        let runs = out.join("runs.jsonl");
        let text = std::fs::read_to_string(&runs).unwrap();
        std::fs::write(&runs, text.lines().next().unwrap().to_string() + "\n").unwrap();
        let mut args = sweep_args(o, "4");
        args.push("--resume");
        let (a, b) = (spawn(&args), spawn(&args));
        for o in [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()] {
            let e = err(&o);
            assert!(
                o.status.success() || (o.status.code() == Some(2) && e.contains("in use by pid")),
                "round {round}: {e}"
            );
        }
        let s = seeds(&runs);
        let distinct: BTreeSet<u64> = s.iter().copied().collect();
        assert_eq!((s.len(), distinct.len()), (4, 4), "round {round}: {s:?}");
    }
}

#[test]
fn two_runs_into_one_folder_leave_one_runs_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = out.to_str().unwrap();
    // Two runs whose every file differs, each long enough (about 0.3 s of wall time
    // here) that the second starts while the first writes: one is refused.
    let args = |duration: &'static str| {
        vec![
            "run",
            "worlds/paper_circle.toml",
            "--set",
            duration,
            "--out",
            o,
        ]
    };
    for round in 0..3 {
        let (a, b) = (
            spawn(&args("sim.duration=30")),
            spawn(&args("sim.duration=31")),
        );
        let outs = [a.wait_with_output().unwrap(), b.wait_with_output().unwrap()];
        let ran: Vec<usize> = (0..2)
            .filter(|&i| matches!(outs[i].status.code(), Some(0 | 1)))
            .collect();
        let errs: Vec<String> = outs.iter().map(err).collect();
        assert_eq!(ran.len(), 1, "round {round}: {errs:?}");
        let refused = &outs[1 - ran[0]];
        assert_eq!(refused.status.code(), Some(2), "round {round}: {errs:?}");
        let e = err(refused);
        assert!(
            e.contains("in use by pid") && e.contains(o),
            "round {round}: {e}"
        );
        let names = ["trace.csv", "playback.json", "events.jsonl", "summary.json"];
        assert_eq!(
            check_run_files(&out, &names).unwrap(),
            None,
            "one run's files"
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let want = [30.0, 31.0][ran[0]];
        assert_eq!(summary["duration"], want, "round {round}: the winner's run");
    }
}

/// Runs paper_circle into `dir` for `duration` seconds (0.5 and 1.0 differ in every
/// file: trace, playback, events and summary).
fn run_into(dir: &Path, duration: f64) {
    let o = clearance(&[
        "run",
        "worlds/paper_circle.toml",
        "--set",
        &format!("sim.duration={duration}"),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", err(&o));
}

#[test]
fn plot_view_and_explain_refuse_a_folder_mixing_two_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run_into(&a, 0.5);
    run_into(&b, 1.0);
    for file in ["trace.csv", "playback.json", "events.jsonl", "summary.json"] {
        assert_ne!(
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
            "{file}: the two runs must differ for the mix to be seen"
        );
    }
    let d = a.to_str().unwrap();
    // One run's own files pass.
    for args in [&["plot", d][..], &["view", d][..], &["explain", d][..]] {
        let o = clearance(args);
        assert!(o.status.success(), "{args:?}: {}", err(&o));
        assert!(!err(&o).contains("warning"), "{args:?}: {}", err(&o));
    }
    for (file, commands) in [
        ("trace.csv", &["plot"][..]),
        ("playback.json", &["plot", "view"][..]),
        ("events.jsonl", &["plot", "view", "explain"][..]),
        ("summary.json", &["plot", "explain"][..]),
    ] {
        let own = std::fs::read(a.join(file)).unwrap();
        std::fs::copy(b.join(file), a.join(file)).unwrap();
        for command in commands {
            let o = clearance(&[command, d]);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{command} with {file} of another run"
            );
            let e = err(&o);
            assert!(
                e.contains(&format!("{}", a.join(file).display())),
                "{command}: {e}"
            );
            assert!(e.contains("files of two runs"), "{command}: {e}");
        }
        std::fs::write(a.join(file), own).unwrap();
    }
    // A folder from before run.json: read as it stands, with a warning.
    std::fs::remove_file(a.join("run.json")).unwrap();
    let o = clearance(&["explain", d]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains("no run.json"), "{}", err(&o));
}

#[test]
fn a_stale_lock_and_partial_files_of_a_dead_process_are_cleaned_on_the_next_start() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("r");
    std::fs::create_dir_all(&run).unwrap();
    let dead = dead_pid();
    let left = Holder {
        pid: dead,
        command: "clearance run worlds/crossing.toml".into(),
        started: "2026-01-01T00:00:00Z".into(),
    };
    std::fs::write(run.join(LOCK_FILE), serde_json::to_string(&left).unwrap()).unwrap();
    let stale = run.join(format!("trace.csv.partial-{dead}"));
    std::fs::write(&stale, "time,q\n0.0,").unwrap();
    // A live process's partial file is not touched.
    let live = run.join(format!("summary.json.partial-{}", std::process::id()));
    std::fs::write(&live, "{").unwrap();
    let run_args = [
        "run",
        "worlds/crossing.toml",
        "--set",
        "sim.duration=0.2",
        "--out",
        run.to_str().unwrap(),
    ];
    let o = clearance(&run_args);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", err(&o));
    let e = err(&o);
    assert!(
        e.contains(&format!("took over the lock left by pid {dead}")),
        "{e}"
    );
    assert!(e.contains("no longer running"), "{e}");
    assert!(e.contains(&format!("removed {}", stale.display())), "{e}");
    assert!(
        !stale.exists(),
        "the dead process's partial file is removed"
    );
    assert!(live.exists(), "a live process's partial file stays");
    // Released cleanly since: the next start has nothing to take over.
    let o = clearance(&run_args);
    assert!(!err(&o).contains("took over"), "{}", err(&o));
    // A sweep folder likewise.
    let sweep = dir.path().join("s");
    std::fs::create_dir_all(&sweep).unwrap();
    std::fs::write(sweep.join(LOCK_FILE), serde_json::to_string(&left).unwrap()).unwrap();
    let stale = sweep.join(format!("summary.json.partial-{dead}"));
    std::fs::write(&stale, "{").unwrap();
    let o = clearance(&sweep_args(sweep.to_str().unwrap(), "1"));
    assert!(o.status.success(), "{}", err(&o));
    let e = err(&o);
    assert!(
        e.contains(&format!("took over the lock left by pid {dead}")),
        "{e}"
    );
    assert!(e.contains(&format!("removed {}", stale.display())), "{e}");
    assert!(!stale.exists());
}

fn vary(out: &Path, vary: &[&str]) -> Output {
    let mut args = vec![
        "stress",
        "worlds/stress_fast.toml",
        "--runs",
        "1",
        "--jobs",
        "1",
        "--set",
        "sim.duration=0.5",
        "--out",
        out.to_str().unwrap(),
    ];
    for v in vary {
        args.extend(["--vary", v]);
    }
    clearance(&args)
}

#[test]
fn vary_is_checked_whole_before_the_first_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    // A bad later value: refused before the first variant runs, nothing left behind.
    let o = vary(&out, &["controller.scheme=inequality,bogus"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    let e = err(&o);
    assert!(e.contains("variant scheme-bogus"), "{e}");
    assert!(
        !out.join("sweep.json").exists(),
        "no sweep.json to block the corrected command"
    );
    assert!(!out.join("scheme-inequality").join("runs.jsonl").exists());
    // ... so the corrected command runs.
    let o = vary(&out, &["controller.scheme=inequality,none"]);
    assert!(o.status.success(), "{}", err(&o));
    // Keys the sweep sets for each seed.
    for key in ["stress.seed=5000,6000", "sim.noise_seed=1,2"] {
        let o = vary(&dir.path().join("k"), &[key]);
        assert_eq!(o.status.code(), Some(2), "{key}");
        assert!(err(&o).contains("cannot be varied"), "{key}: {}", err(&o));
    }
    // The same value twice, and two values that make one world.
    let o = vary(
        &dir.path().join("t"),
        &["controller.scheme=none,inequality,none"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("the value none is given twice"),
        "{}",
        err(&o)
    );
    let o = vary(
        &dir.path().join("w"),
        &["controller.safety_margin=0.05,0.050"],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = err(&o);
    assert!(e.contains("make the same world"), "{e}");
    assert!(
        e.contains("safety_margin-0.05 and safety_margin-0.050"),
        "{e}"
    );
}

fn sweep_into(out: &Path, shard: &str) {
    let mut args = sweep_args(out.to_str().unwrap(), "4");
    args.extend(["--shard", shard]);
    let o = clearance(&args);
    assert!(o.status.success(), "{}", err(&o));
}

#[test]
fn stress_report_refuses_foreign_seeds_and_its_own_input_as_out() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    sweep_into(&a, "0/2");
    sweep_into(&b, "1/2");
    let ab = [a.to_str().unwrap(), b.to_str().unwrap()];
    // --out naming a shard: refused, its summary.json untouched.
    let before = std::fs::read(a.join("summary.json")).unwrap();
    let o = clearance(&["stress-report", ab[0], ab[1], "--out", ab[0]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("that is one of the folders being merged"),
        "{}",
        err(&o)
    );
    assert_eq!(std::fs::read(a.join("summary.json")).unwrap(), before);
    let merged = dir.path().join("m");
    let m = merged.to_str().unwrap();
    let o = clearance(&["stress-report", ab[0], ab[1], "--out", m]);
    assert!(o.status.success(), "{}", err(&o));
    // A record of another shard's seed (5001 is odd: shard 1/2's), and one outside the
    // seeds planned (5000..5003), each refused naming the seed and the file.
    let runs = a.join("runs.jsonl");
    let own = std::fs::read_to_string(&runs).unwrap();
    let line = own.lines().next().unwrap();
    for foreign in [5001u64, 9000] {
        let mut r: serde_json::Value = serde_json::from_str(line).unwrap();
        r["seed"] = foreign.into();
        std::fs::write(&runs, format!("{own}{r}\n")).unwrap();
        let o = clearance(&["stress-report", ab[0], ab[1], "--out", m]);
        assert_eq!(o.status.code(), Some(2), "{foreign}");
        let e = err(&o);
        assert!(
            e.contains(&format!("seed {foreign} is not one of this sweep's")),
            "{e}"
        );
        assert!(
            e.contains(runs.to_str().unwrap()) && e.contains("seeds 5000 to 5003"),
            "{e}"
        );
    }
}

#[test]
fn shard_auto_refuses_slurm_and_kubernetes_variables_that_disagree() {
    let dir = tempfile::tempdir().unwrap();
    let out: PathBuf = dir.path().join("s");
    let mut args = sweep_args(out.to_str().unwrap(), "2");
    args.extend(["--shard", "auto"]);
    let o = clearance_env(
        &args,
        &[
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
            ("JOB_COMPLETION_INDEX", "1"),
            ("CLEARANCE_SHARD_COUNT", "2"),
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    let e = err(&o);
    assert!(e.contains("Slurm and Kubernetes disagree"), "{e}");
    assert!(e.contains("shard 0/2") && e.contains("index 1 of 2"), "{e}");
    assert!(!out.join("runs.jsonl").exists());
}

#[test]
fn the_library_refuses_a_held_run_folder_and_writes_nothing_there() {
    let dir = tempfile::tempdir().unwrap();
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml");
    let w = clearance::World::load_with(world, &["sim.duration=0.1".to_string()]).unwrap();
    let lock = FolderLock::acquire(dir.path()).unwrap();
    let e = clearance::run::run_to_dir(&w, dir.path()).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::WouldBlock, "{e}");
    let me = format!("in use by pid {}", std::process::id());
    assert!(e.to_string().contains(&me), "{e}");
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, [LOCK_FILE], "nothing written into a held folder");
    drop(lock);
    clearance::run::run_to_dir(&w, dir.path()).unwrap();
    let files: Vec<&str> = clearance::run::RUN_FILES.iter().map(|(n, _)| *n).collect();
    assert_eq!(check_run_files(dir.path(), &files).unwrap(), None);
}
