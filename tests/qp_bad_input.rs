//! `clearance qp` (and every subcommand's stdout) under bad input: every class of hostile
//! line gets its own error line naming the field, never a panic, a `null` (a NaN or ∞
//! serialised), a lost later line or a lost exit status. A property test mutates valid
//! lines at random and feeds them through one run per solver.

use clearance::qp::{MAX_QP_ENTRY, MAX_ROWS, MAX_VARIABLES, Qp, QpError};
use clearance::solver::{
    MAX_LINE_BYTES, ResultJson, Solution, SolveReport, Solver, SolverKind, Status,
};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde_json::Value;
use std::io::Write;
use std::process::{Command, Stdio};

/// From tests/cli_qp.rs: solved at x = (0.7, 0.3).
const GOOD: &str =
    r#"{"A":[[1,1]],"b":[1],"F":[[1,0],[0,1]],"lower":[0.7,null],"upper":[null,null]}"#;
/// From tests/cli_qp.rs: x₁ ≥ 1 and −x₁ ≥ 1.
const INFEASIBLE: &str =
    r#"{"A":[[1,1]],"b":[1],"F":[[1,0],[-1,0]],"lower":[1,1],"upper":[null,null]}"#;
/// A general cost (Q ≠ I, q ≠ 0) with active box rows (tests/solvers.rs).
const COST: &str = r#"{"A":[[1,1,1]],"b":[1],"F":[[1,0,0],[0,1,0],[0,0,1]],"lower":[0,0,0],"upper":[0.45,0.45,0.45],"Q":[[4,1,0],[1,3,0.5],[0,0.5,2]],"q":[-1,2,0]}"#;
/// Bounds only, no equality rows.
const BOX: &str = r#"{"F":[[1,0],[0,1]],"lower":[1,null],"upper":[2,3],"q":[1,1]}"#;

/// Runs `clearance qp --solver S` on `input`; (stdout, stderr, exit code). Stdin is
/// written from a thread so that a large input cannot deadlock against the output.
fn qp(solver: &str, input: &[u8]) -> (String, String, i32) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(["qp", "--solver", solver])
        .env("NO_COLOR", "1")
        .env("RUST_BACKTRACE", "0")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_vec();
    let writer = std::thread::spawn(move || stdin.write_all(&input));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
        out.status.code().unwrap(),
    )
}

/// The output lines as JSON, checked: one per input line, no `null` anywhere (what serde
/// writes for a NaN or ∞) and no panic on stderr.
fn answers(solver: &str, input: &[u8], expected_lines: usize) -> (Vec<Value>, String, i32) {
    let (out, err, code) = qp(solver, input);
    assert!(!err.contains("panicked"), "{solver}: {err}");
    let lines: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{solver}: {l}: {e}")))
        .collect();
    assert_eq!(lines.len(), expected_lines, "{solver}: {out}\n{err}");
    for l in &lines {
        assert!(all_finite(l), "{solver}: {l}");
    }
    (lines, err, code)
}

/// No `null` and no non-finite number anywhere in `v`.
fn all_finite(v: &Value) -> bool {
    match v {
        Value::Null => false,
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(all_finite),
        Value::Object(o) => o.values().all(all_finite),
        Value::Bool(_) | Value::String(_) => true,
    }
}

fn error_of(line: &Value) -> &str {
    line["error"]
        .as_str()
        .unwrap_or_else(|| panic!("expected an error line, got {line}"))
}

const SOLVERS: [&str; 3] = ["sdnn", "dnn", "clarabel"];

/// Each bad line, followed by GOOD: the bad one gets an error line with `message`, named
/// on stderr as `<stdin>:1: ...`, and GOOD is still solved after it; exit status 2.
fn refused_then_good(bad: &str, message: &str) {
    for solver in SOLVERS {
        let (lines, err, code) = answers(solver, format!("{bad}\n{GOOD}\n").as_bytes(), 2);
        let e = error_of(&lines[0]);
        assert!(e.contains(message), "{solver}: {bad}: {e}");
        assert_eq!(lines[0]["line"], 1);
        assert!(err.contains(&format!("<stdin>:1: {e}")), "{solver}: {err}");
        assert_eq!(lines[1]["status"], "solved", "{solver}: {bad}");
        assert_eq!(code, 2, "{solver}: {bad}");
    }
}

#[test]
fn huge_values_are_refused_naming_the_field_and_index() {
    // 1e308 in F made the networks' row norms overflow to NaN and panic in a clamp.
    for (bad, message) in [
        (
            r#"{"A":[[1,1]],"b":[1],"F":[[1e308,0],[0,1]],"lower":[0.7,null],"upper":[null,null]}"#,
            "F[0][0] is 1e308; expected a number of magnitude at most 1e150",
        ),
        (
            r#"{"A":[[1,1]],"b":[1],"F":[[1,0],[0,-1e308]],"lower":[0.7,null],"upper":[null,null]}"#,
            "F[1][1] is -1e308",
        ),
        (r#"{"A":[[1,1]],"b":[1e151]}"#, "b[0] is 1e151"),
        (r#"{"A":[[1,2e200]],"b":[1]}"#, "A[0][1] is 2e200"),
        (r#"{"Q":[[1,0],[0,1e300]]}"#, "Q[1][1] is 1e300"),
        (r#"{"q":[0,-1e160]}"#, "q[1] is -1e160"),
        (
            r#"{"F":[[1,1]],"lower":[null],"upper":[1e200]}"#,
            "upper[0] is 1e200",
        ),
    ] {
        refused_then_good(bad, message);
    }
    // the limit itself is accepted
    let (lines, _, code) = answers("sdnn", br#"{"A":[[1e150,1]],"b":[1e150]}"#, 1);
    assert!(lines[0]["status"].is_string(), "{}", lines[0]);
    assert_eq!(code, 0);
}

#[test]
fn an_empty_q_is_refused_not_a_clarabel_panic() {
    // n = 0 made Clarabel index an empty factorisation and panic.
    refused_then_good(
        r#"{"q":[]}"#,
        "q is empty: a QP needs at least one variable",
    );
    refused_then_good(r#"{"A":[[]],"b":[0]}"#, "A[0] is empty");
    refused_then_good(r#"{"Q":[]}"#, "cannot tell the number of variables");
}

#[test]
fn an_overflowing_literal_is_refused_naming_the_field() {
    // JSON has no NaN or ∞; serde_json refuses 1e999 rather than reading it as ∞.
    refused_then_good(
        r#"{"A":[[1,1]],"b":[1e999]}"#,
        "b[0]: number out of range at line 1 column",
    );
    refused_then_good(
        r#"{"A":[[1,1]],"b":[1],"F":[[-1e999,0]],"lower":[0],"upper":[null]}"#,
        "F[0][0]: number out of range",
    );
}

#[test]
fn mismatched_dimensions_are_refused() {
    for (bad, message) in [
        (
            r#"{"A":[[1,1]],"b":[1,2]}"#,
            "b: expected 1 entries, got 2 entries",
        ),
        (r#"{"A":[[1,1]]}"#, "b: expected 1 entries, got 0 entries"),
        (
            r#"{"A":[[1,1],[1]],"b":[1,2]}"#,
            "A row 1 has 1 entries, expected 2",
        ),
        (
            r#"{"F":[[1,1],[1,0,0]],"lower":[0,0],"upper":[1,1]}"#,
            "F row 1 has 3 entries, expected 2",
        ),
        (
            r#"{"A":[[1,1]],"b":[1],"F":[[1,0]],"lower":[0,1],"upper":[1]}"#,
            "lower: expected 1 entries, got 2 entries",
        ),
        (
            r#"{"A":[[1,1]],"b":[1],"F":[[1,0]],"lower":[0],"upper":[]}"#,
            "upper: expected 1 entries, got 0 entries",
        ),
        (
            r#"{"A":[[1,1]],"b":[1],"Q":[[1,0],[0,1],[0,0]]}"#,
            "Q: expected 2×2, got 3×2",
        ),
        (
            r#"{"A":[[1,1]],"b":[1],"Q":[[1,0,0],[0,1,0]]}"#,
            "Q row 0 has 3 entries, expected 2",
        ),
        (
            r#"{"A":[[1,1]],"b":[1],"q":[1,2,3]}"#,
            "q: expected 2 entries, got 3 entries",
        ),
    ] {
        refused_then_good(bad, message);
    }
}

#[test]
fn too_large_sizes_are_refused_before_allocating() {
    // n = 10⁶ zeros in q asked the networks for an n×n matrix: 8 TB, an abort.
    let zeros = |k: usize| vec!["0"; k].join(",");
    let big_n = format!(r#"{{"q":[{}]}}"#, zeros(1_000_000));
    refused_then_good(
        &big_n,
        "q has 1000000 entries: at most 500 variables are supported",
    );
    let just_over = format!(r#"{{"q":[{}]}}"#, zeros(MAX_VARIABLES + 1));
    refused_then_good(&just_over, "at most 500 variables");
    let rows = vec!["[1]"; MAX_ROWS + 1].join(",");
    refused_then_good(
        &format!(r#"{{"F":[{rows}]}}"#),
        "F has 1001 rows: at most 1000 are supported",
    );
    refused_then_good(&format!(r#"{{"A":[{rows}]}}"#), "A has 1001 rows");
}

#[test]
fn an_overlong_line_is_refused_and_skipped() {
    let mut input = vec![b' '; MAX_LINE_BYTES + 10];
    input.extend_from_slice(format!("\n{GOOD}\n").as_bytes());
    let (lines, err, code) = answers("sdnn", &input, 2);
    assert!(
        error_of(&lines[0]).contains("line longer than 16777216 bytes"),
        "{err}"
    );
    assert_eq!(lines[1]["status"], "solved");
    assert_eq!(code, 2);
    // a line of exactly the limit is read
    let mut input = GOOD.as_bytes().to_vec();
    input.resize(MAX_LINE_BYTES, b' ');
    input.push(b'\n');
    let (lines, _, code) = answers("sdnn", &input, 1);
    assert_eq!(lines[0]["status"], "solved");
    assert_eq!(code, 0);
}

#[test]
fn an_invalid_utf8_line_is_one_error_line_and_the_rest_is_answered() {
    // One invalid byte used to end the stream: no later line was answered.
    let mut input = Vec::new();
    input.extend_from_slice(format!("{GOOD}\n").as_bytes());
    input.extend_from_slice(b"{\"A\":[[1,1]],\"b\":[\xff1]}\n");
    input.extend_from_slice(format!("{INFEASIBLE}\n").as_bytes());
    input.extend_from_slice(b"\xc3\n"); // a lone lead byte
    input.extend_from_slice(GOOD.as_bytes()); // no newline at the end
    for solver in SOLVERS {
        let (lines, err, code) = answers(solver, &input, 5);
        assert_eq!(lines[0]["status"], "solved");
        assert_eq!(lines[1]["line"], 2);
        assert!(
            error_of(&lines[1])
                .contains("not UTF-8: invalid utf-8 sequence of 1 bytes from index 18"),
            "{}",
            lines[1]
        );
        assert!(err.contains("<stdin>:2: not UTF-8"), "{err}");
        assert_eq!(lines[2]["status"], "infeasible");
        assert_eq!(lines[3]["line"], 4);
        assert!(err.contains("<stdin>:4: not UTF-8"), "{err}");
        assert_eq!(lines[4]["status"], "solved", "an unterminated last line");
        assert_eq!(code, 2);
    }
}

#[test]
fn a_non_finite_answer_is_reported_not_converged_never_null() {
    // Within the magnitude limit and valid, but the arithmetic still overflows: the SDNN
    // answered {"status":"solved", "objective": null}, the DNN "x": [null, null].
    for bad in [
        r#"{"A":[[1,1]],"b":[1e150],"F":[[1,0],[0,1]],"lower":[0.7,null],"upper":[null,null],"q":[1e150,-1e150],"Q":[[1e-150,0],[0,1e-150]]}"#,
        r#"{"A":[[1e-300,1e-300]],"b":[1e150]}"#,
    ] {
        for solver in SOLVERS {
            let (lines, _, code) = answers(solver, format!("{bad}\n{GOOD}\n").as_bytes(), 2);
            let status = lines[0]["status"].as_str().unwrap();
            assert!(
                ["solved", "infeasible", "not_converged"].contains(&status),
                "{solver}: {}",
                lines[0]
            );
            assert_eq!(lines[1]["status"], "solved", "{solver}");
            assert_eq!(code, 0, "{solver}: a hard QP is not bad input");
        }
    }
    for (bad, solver) in [
        (
            r#"{"A":[[1,1]],"b":[1e150],"F":[[1,0],[0,1]],"lower":[0.7,null],"upper":[null,null],"q":[1e150,-1e150],"Q":[[1e-150,0],[0,1e-150]]}"#,
            "sdnn",
        ),
        (r#"{"A":[[1e-300,1e-300]],"b":[1e150]}"#, "dnn"),
    ] {
        let (lines, _, _) = answers(solver, format!("{bad}\n").as_bytes(), 1);
        assert_eq!(
            lines[0]["status"], "not_converged",
            "{solver}: {}",
            lines[0]
        );
        assert_eq!(lines[0]["x"], serde_json::json!([0.0, 0.0]), "{solver}");
    }
}

#[test]
fn result_json_never_holds_a_non_finite_number() {
    let qp = Qp::new(
        DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
        DVector::from_element(1, 1.0),
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DVector::zeros(0),
    )
    .unwrap();
    let report = |status, objective, violation| SolveReport {
        status,
        claimed: status,
        iterations: 3,
        residual: violation,
        violation,
        kkt: None,
        objective,
    };
    for (x, r, status) in [
        (
            [f64::NAN, 0.5],
            report(Status::Solved, 0.1, 0.0),
            "not_converged",
        ),
        (
            [0.5, 0.5],
            report(Status::Solved, f64::INFINITY, 0.0),
            "not_converged",
        ),
        (
            [0.5, 0.5],
            report(Status::Solved, 0.1, f64::NAN),
            "not_converged",
        ),
        (
            [f64::INFINITY, 0.5],
            report(Status::Infeasible, 0.1, 0.0),
            "infeasible",
        ),
        (
            [f64::NAN, 0.5],
            report(Status::NotConverged, f64::NAN, 0.0),
            "not_converged",
        ),
    ] {
        let sol = Solution {
            x: DVector::from_row_slice(&x),
            report: r,
            multipliers: None,
            certificate: None,
        };
        let line = serde_json::to_value(ResultJson::new(&qp, &sol)).unwrap();
        assert!(all_finite(&line), "{line}");
        assert_eq!(line["status"], status);
        assert_eq!(line["x"], serde_json::json!([0.0, 0.0]));
        assert_eq!(line["objective"], 0.0);
        // x = 0 misses x₁ + x₂ = 1 by 1, at a distance 1/√2 from the line
        assert_eq!(
            line["residual"],
            1.0 / 2f64.sqrt(),
            "the violation of x = 0"
        );
        assert_eq!(line["iterations"], 3);
    }
    // a finite answer passes through unchanged
    let sol = Solution {
        x: DVector::from_row_slice(&[0.5, 0.5]),
        report: report(Status::Solved, 0.25, 1e-12),
        multipliers: None,
        certificate: None,
    };
    let line = serde_json::to_value(ResultJson::new(&qp, &sol)).unwrap();
    assert_eq!(
        line,
        serde_json::json!({"status":"solved","claimed":"solved","x":[0.5,0.5],"objective":0.25,"iterations":3,"residual":1e-12})
    );
}

/// A solver that panics on its first call, then returns x = 0.
#[derive(Debug, Default)]
struct Panicky {
    calls: usize,
    resets: usize,
}

impl Solver for Panicky {
    fn name(&self) -> &'static str {
        "panicky"
    }
    fn solve(&mut self, qp: &Qp) -> Solution {
        self.calls += 1;
        if self.calls == 1 {
            panic!("index out of bounds: the len is 0 but the index is 0");
        }
        Solution {
            x: DVector::zeros(qp.n()),
            report: SolveReport::without_solve(Status::NotConverged),
            multipliers: None,
            certificate: None,
        }
    }
    fn reset(&mut self) {
        self.resets += 1;
    }
}

#[test]
fn a_solver_panic_is_an_error_for_that_line_only() {
    // `clearance qp` solves each line through ResultJson::solve: a panic left in any
    // solver (Clarabel's on n = 0 was one) must cost one line, not the stream.
    let qp = Qp::new(
        DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
        DVector::from_element(1, 1.0),
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DVector::zeros(0),
    )
    .unwrap();
    let mut solver = Panicky::default();
    let e = ResultJson::solve(&mut solver, &qp).unwrap_err();
    assert_eq!(
        e,
        "solver panicky panicked: index out of bounds: the len is 0 but the index is 0"
    );
    assert_eq!(solver.resets, 1, "no state of the broken solve is kept");
    let next = ResultJson::solve(&mut solver, &qp).unwrap();
    assert_eq!(next.status, Status::NotConverged);
    // and the real solvers go through the same path
    for kind in SolverKind::ALL {
        let mut s = kind.build(Default::default());
        assert_eq!(
            ResultJson::solve(s.as_mut(), &qp).unwrap().status,
            Status::Solved
        );
    }
}

#[test]
fn qp_new_enforces_the_same_limits() {
    let ok = |n: usize, p: usize, v: f64| {
        Qp::new(
            DMatrix::zeros(0, n),
            DVector::zeros(0),
            DMatrix::from_element(p, n, v),
            DVector::from_element(p, -1.0),
            DVector::from_element(p, f64::INFINITY),
        )
    };
    assert!(ok(2, 1, MAX_QP_ENTRY).is_ok());
    assert_eq!(ok(0, 0, 1.0), Err(QpError::NoVariables));
    assert_eq!(
        ok(MAX_VARIABLES + 1, 0, 1.0),
        Err(QpError::TooLarge {
            what: "variables",
            got: 501,
            limit: 500
        })
    );
    assert_eq!(
        ok(1, MAX_ROWS + 1, 1.0).unwrap_err().to_string(),
        "rows of F: 1001, more than the limit of 1000"
    );
    assert_eq!(
        ok(2, 1, -1e151).unwrap_err().to_string(),
        "F: entry 0 is -1e151; expected magnitude at most 1e150"
    );
    let e = ok(2, 1, 1.0)
        .unwrap()
        .with_cost(None, Some(DVector::from_row_slice(&[0.0, 1e300])));
    assert_eq!(
        e,
        Err(QpError::OutOfRange {
            what: "q",
            index: 1,
            value: 1e300
        })
    );
    let big_bound = Qp::new(
        DMatrix::zeros(0, 1),
        DVector::zeros(0),
        DMatrix::from_element(1, 1, 1.0),
        DVector::from_element(1, f64::NEG_INFINITY),
        DVector::from_element(1, 1e200),
    );
    assert!(matches!(
        big_bound,
        Err(QpError::OutOfRange { what: "upper", .. })
    ));
}

/// Spawns `clearance ARGS` with its stdout's read end closed at once (as `| head -c 0`
/// would); (exit code, stderr).
fn with_stdout_closed(args: &[&str], stdin: &[u8]) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut pipe = child.stdin.take().unwrap();
    let input = stdin.to_vec();
    // the command may stop reading early: a failed write here is expected
    let writer = std::thread::spawn(move || {
        let _ = pipe.write_all(&input);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    (
        out.status.code().expect("exited, not killed by a signal"),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_closed_stdout_keeps_the_exit_status() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("crossing");
    let (code, err) = with_stdout_closed(
        &[
            "run",
            "worlds/crossing.toml",
            "--out",
            out.to_str().unwrap(),
            "--set",
            "sim.duration=0.2",
        ],
        b"",
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(code, 0, "{err}");
    assert!(
        out.join("summary.json").exists(),
        "the run still wrote its files"
    );
    for args in [
        &["check", "worlds/crossing.toml"][..],
        &["robot", "urdf/pa10.urdf"],
    ] {
        let (code, err) = with_stdout_closed(args, b"");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(code, 0, "{args:?}: {err}");
    }
    // `clearance qp` ends the stream with the status so far: 0 after good lines...
    let good = format!("{GOOD}\n").repeat(200);
    let (code, err) = with_stdout_closed(&["qp"], good.as_bytes());
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    assert_eq!(code, 0, "{err}");
    // ...and 2 once a bad line was read
    let (code, err) = with_stdout_closed(&["qp"], format!("{{}}\n{good}").as_bytes());
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(code, 2, "{err}");
}

// ---------------------------------------------------------------------------------
// Property test: random mutations of valid lines through one run per solver.

/// The valid lines the mutations start from.
const BASES: [&str; 4] = [GOOD, INFEASIBLE, COST, BOX];

/// Values a number may be replaced by.
const VALUES: [&str; 12] = [
    "0", "-1", "-0.5", "1e150", "-1e150", "1e151", "1e308", "-1e308", "1e999", "-1e999", "1e-320",
    "null",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace a number (or `null`) by one of [`VALUES`].
    Number(prop::sample::Index, &'static str),
    /// Remove a top-level key.
    DropKey(prop::sample::Index),
    /// Put one more element at the front of an array.
    AddElement(prop::sample::Index, &'static str),
    /// Cut the line short (keeping at least one byte).
    Truncate(prop::sample::Index),
    /// Insert any byte but a newline.
    InsertByte(prop::sample::Index, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let index = any::<prop::sample::Index>;
    let value = || prop::sample::select(&VALUES[..]);
    prop_oneof![
        3 => (index(), value()).prop_map(|(i, v)| Mutation::Number(i, v)),
        1 => index().prop_map(Mutation::DropKey),
        1 => (index(), value()).prop_map(|(i, v)| Mutation::AddElement(i, v)),
        1 => index().prop_map(Mutation::Truncate),
        1 => (index(), any::<u8>().prop_filter("not a newline", |&b| b != b'\n'))
            .prop_map(|(i, b)| Mutation::InsertByte(i, b)),
    ]
}

/// Byte ranges of the numbers and `null`s of a line.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let start = i;
        if text[i..].starts_with(b"null") {
            i += 4;
        } else if text[i] == b'-' || text[i].is_ascii_digit() {
            i += 1;
            while i < text.len() && (text[i].is_ascii_digit() || b".eE+-".contains(&text[i])) {
                i += 1;
            }
        } else {
            i += 1;
            continue;
        }
        spans.push((start, i));
    }
    spans
}

fn apply(text: &[u8], m: &Mutation) -> Vec<u8> {
    let mut t = text.to_vec();
    match m {
        Mutation::Number(i, v) => {
            let spans = numbers(&t);
            if !spans.is_empty() {
                let (a, b) = spans[i.index(spans.len())];
                t.splice(a..b, v.bytes());
            }
        }
        Mutation::DropKey(i) => {
            if let Ok(Value::Object(mut o)) = serde_json::from_slice::<Value>(&t)
                && !o.is_empty()
            {
                let key = o.keys().nth(i.index(o.len())).unwrap().clone();
                o.remove(&key);
                t = serde_json::to_vec(&Value::Object(o)).unwrap();
            }
        }
        Mutation::AddElement(i, v) => {
            let opens: Vec<usize> = (0..t.len()).filter(|&k| t[k] == b'[').collect();
            if !opens.is_empty() {
                let at = opens[i.index(opens.len())] + 1;
                let closes = t.get(at) == Some(&b']');
                let insert = if closes {
                    v.to_string()
                } else {
                    format!("{v},")
                };
                t.splice(at..at, insert.bytes());
            }
        }
        Mutation::Truncate(i) => {
            if t.len() > 1 {
                t.truncate(1 + i.index(t.len() - 1));
            }
        }
        Mutation::InsertByte(i, b) => {
            let at = i.index(t.len() + 1);
            t.insert(at, *b);
        }
    }
    t
}

/// Whether `clearance qp` skips the line (blank after UTF-8 decoding).
fn blank(line: &[u8]) -> bool {
    std::str::from_utf8(line).is_ok_and(|s| s.trim().is_empty())
}

/// One batch through one solver: one output line per non-blank input line, each valid
/// JSON with an error naming its line or a known status, every number finite, exit
/// status 2 exactly when some line was refused, and no panic.
fn check_batch(solver: &str, lines: &[Vec<u8>]) -> Result<(), TestCaseError> {
    let mut input = Vec::new();
    for l in lines {
        input.extend_from_slice(l);
        input.push(b'\n');
    }
    let (out, err, code) = qp(solver, &input);
    prop_assert!(!err.contains("panicked"), "{solver}: {err}");
    let numbered: Vec<usize> = (1..=lines.len())
        .filter(|&k| !blank(&lines[k - 1]))
        .collect();
    let outputs: Vec<&str> = out.lines().collect();
    prop_assert_eq!(outputs.len(), numbered.len(), "{}: {}", solver, out);
    let mut refused = false;
    for (o, &k) in outputs.iter().zip(&numbered) {
        let v: Value = serde_json::from_str(o)
            .map_err(|e| TestCaseError::fail(format!("{solver}: {o}: {e}")))?;
        prop_assert!(all_finite(&v), "{}: {}", solver, o);
        if let Some(e) = v.get("error") {
            refused = true;
            prop_assert!(e.is_string(), "{}", o);
            prop_assert_eq!(&v["line"], &Value::from(k), "{}", o);
            let named = format!("<stdin>:{k}: ");
            prop_assert!(err.contains(&named), "{}: no {} in {}", solver, named, err);
        } else {
            let status = v["status"].as_str().unwrap_or("");
            prop_assert!(
                ["solved", "infeasible", "not_converged"].contains(&status),
                "{}: {}",
                solver,
                o
            );
            let x = v["x"].as_array();
            prop_assert!(x.is_some_and(|x| !x.is_empty()), "{}: {}", solver, o);
        }
    }
    prop_assert_eq!(code, if refused { 2 } else { 0 }, "{}: {}", solver, err);
    Ok(())
}

#[test]
fn mutated_lines_get_one_finite_answer_each_never_a_panic() {
    let config = Config {
        cases: 64,
        failure_persistence: None,
        ..Config::default()
    };
    // a fixed seed: the same 64 batches on every run and machine
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let line = (0..BASES.len(), prop::collection::vec(mutation(), 0..4));
    let outcome = runner.run(&prop::collection::vec(line, 1..10), |batch| {
        let lines: Vec<Vec<u8>> = batch
            .iter()
            .map(|(base, ms)| {
                ms.iter()
                    .fold(BASES[*base].as_bytes().to_vec(), |t, m| apply(&t, m))
            })
            .collect();
        for solver in ["sdnn", "clarabel"] {
            check_batch(solver, &lines)?;
        }
        Ok(())
    });
    if let Err(e) = outcome {
        panic!("{e}");
    }
}

#[test]
fn mutations_do_change_the_line() {
    // guards the property test itself: every kind of mutation finds something to edit
    let i = any::<prop::sample::Index>()
        .new_tree(&mut TestRunner::deterministic())
        .unwrap()
        .current();
    for base in BASES {
        assert!(numbers(base.as_bytes()).len() >= 8, "{base}");
        for m in [
            Mutation::Number(i, "1e308"),
            Mutation::DropKey(i),
            Mutation::AddElement(i, "0"),
            Mutation::Truncate(i),
            Mutation::InsertByte(i, 0xff),
        ] {
            assert_ne!(apply(base.as_bytes(), &m), base.as_bytes(), "{m:?}");
        }
    }
}
