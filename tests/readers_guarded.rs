//! Issue 26, item 5: a world file or trace.csv that is /dev/zero grew to 2–8 GB; FIFOs
//! hung `plot`, `view` and `stress-report`.
//!
//! Every input goes through one guarded reader (`clearance::input`): regular files only,
//! refused from their metadata before opening, each kind within its size cap. Each case
//! runs the command line with a deadline, so a reader that blocks fails the test.

#![cfg(unix)]

use clearance::input::{self, MAX_TRACE_BYTES, ReadError};
use std::os::unix::fs::symlink;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Runs the binary with `args` from the package root; kills it and fails the test if it
/// has not ended in 60 s (these cases take milliseconds). Returns (exit code, stderr).
fn clearance(args: &[&str]) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // stderr read on its own thread, so a long report cannot fill the pipe and block
    let mut pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut err = String::new();
        std::io::Read::read_to_string(&mut pipe, &mut err).unwrap();
        err
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("clearance {args:?} did not end in 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    // one line: the report may be wrapped and framed
    let err = reader.join().unwrap().replace('│', " ");
    let err = err.split_whitespace().collect::<Vec<_>>().join(" ");
    (status.code().unwrap_or(-1), err)
}

fn mkfifo(path: &Path) -> bool {
    Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

/// The outputs of a short real run, in `dir/run`.
fn a_run(dir: &Path) -> PathBuf {
    let out = dir.join("run");
    let (code, err) = clearance(&[
        "run",
        "worlds/paper_circle.toml",
        "--set",
        "task.duration=0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    // 0, or 1 when the shortened run misses the world's [expect]: the outputs are written
    assert!(code == 0 || code == 1, "{err}");
    assert!(out.join("trace.csv").is_file(), "{err}");
    out
}

#[test]
fn the_guarded_reader_refuses_devices_fifos_folders_and_oversized_files_unread() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(
        input::read_capped(Path::new("/dev/zero"), 1 << 20),
        Err(ReadError::NotAFile("a character device"))
    );
    assert_eq!(
        input::read_capped(dir.path(), 1 << 20),
        Err(ReadError::NotAFile("a directory"))
    );
    let fifo = dir.path().join("fifo");
    if mkfifo(&fifo) {
        // refused from its metadata: opening it would block until a writer came
        assert_eq!(
            input::read_capped(&fifo, 1 << 20),
            Err(ReadError::NotAFile("a FIFO"))
        );
    }
    let big = dir.path().join("trace.csv");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(MAX_TRACE_BYTES + 1)
        .unwrap(); // sparse: no disk used
    assert_eq!(
        input::read_capped(&big, MAX_TRACE_BYTES),
        Err(ReadError::TooLarge {
            size: MAX_TRACE_BYTES + 1,
            max: MAX_TRACE_BYTES
        })
    );
    let missing = input::read_capped(&dir.path().join("none"), 10).unwrap_err();
    assert!(missing.is_not_found(), "{missing:?}");
}

#[test]
fn a_world_file_that_is_dev_zero_or_a_fifo_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let zero = dir.path().join("zero.toml");
    symlink("/dev/zero", &zero).unwrap();
    let (code, err) = clearance(&["check", zero.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("not a regular file (a character device)"),
        "{err}"
    );
    let fifo = dir.path().join("fifo.toml");
    if mkfifo(&fifo) {
        let (code, err) = clearance(&["check", fifo.to_str().unwrap()]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("not a regular file (a FIFO)"), "{err}");
    }
}

#[test]
fn plot_and_view_refuse_fifos_and_devices_among_a_runs_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let run = a_run(dir.path());
    for (file, commands) in [
        ("trace.csv", &["plot"][..]),
        ("summary.json", &["plot"][..]),
        ("playback.json", &["plot", "view"][..]),
    ] {
        let path = run.join(file);
        let saved = std::fs::read(&path).unwrap();
        for make in ["fifo", "zero"] {
            std::fs::remove_file(&path).unwrap();
            if make == "fifo" {
                if !mkfifo(&path) {
                    continue;
                }
            } else {
                symlink("/dev/zero", &path).unwrap();
            }
            for command in commands {
                let (code, err) = clearance(&[command, run.to_str().unwrap()]);
                assert_eq!(code, 2, "{command} with {file} a {make}: {err}");
                assert!(err.contains(file), "{command}: {err}");
                assert!(err.contains("not a regular file"), "{command}: {err}");
            }
        }
        std::fs::remove_file(&path).unwrap();
        std::fs::write(&path, saved).unwrap();
    }
    // and the restored folder plots again
    let (code, err) = clearance(&["plot", run.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn stress_report_refuses_a_fifo_runs_jsonl_or_sweep_json() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("s");
    let (code, err) = clearance(&[
        "stress",
        "worlds/stress_fast.toml",
        "--runs",
        "1",
        "--jobs",
        "1",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for file in ["runs.jsonl", "sweep.json"] {
        let path = sweep.join(file);
        let saved = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        if !mkfifo(&path) {
            return;
        }
        let merged = dir.path().join("m");
        let (code, err) = clearance(&[
            "stress-report",
            sweep.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{file}: {err}");
        assert!(err.contains("not a regular file (a FIFO)"), "{file}: {err}");
        std::fs::remove_file(&path).unwrap();
        std::fs::write(&path, saved).unwrap();
    }
}

#[test]
fn qp_takes_a_regular_file_and_streams_only_from_standard_input() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("qps.jsonl");
    if mkfifo(&fifo) {
        let (code, err) = clearance(&["qp", fifo.to_str().unwrap()]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("not a regular file (a FIFO)"), "{err}");
        assert!(err.contains("standard input"), "{err}");
    }
    let (code, err) = clearance(&["qp", "/dev/zero"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("not a regular file (a character device)"),
        "{err}"
    );
}
