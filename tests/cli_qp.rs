//! `clearance qp`: JSON Lines in, one result per line out, bad lines named.

mod common;

use common::clearance_qp as run_qp;

const GOOD: &str =
    r#"{"A":[[1,1]],"b":[1],"F":[[1,0],[0,1]],"lower":[0.7,null],"upper":[null,null]}"#;
const INFEASIBLE: &str =
    r#"{"A":[[1,1]],"b":[1],"F":[[1,0],[-1,0]],"lower":[1,1],"upper":[null,null]}"#;

#[test]
fn every_solver_answers_each_line_and_names_the_bad_one() {
    let input = format!("{GOOD}\n{{\"A\": oops}}\n{INFEASIBLE}\n{GOOD}\n");
    for solver in ["sdnn", "dnn", "clarabel"] {
        let (out, err, code) = run_qp(solver, &input);
        let lines: Vec<serde_json::Value> = out
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 4, "{solver}: {out}");
        assert_eq!(lines[0]["status"], "solved", "{solver}");
        let x0 = lines[0]["x"][0].as_f64().unwrap();
        assert!((x0 - 0.7).abs() < 1e-8, "{solver}: x = {}", lines[0]["x"]);
        assert_eq!(lines[1]["line"], 2);
        assert!(err.contains("<stdin>:2:"), "{solver}: {err}");
        assert_eq!(lines[2]["status"], "infeasible", "{solver}");
        assert_eq!(lines[3]["status"], "solved", "{solver}");
        for l in [&lines[0], &lines[2]] {
            assert!(
                l["objective"].is_number()
                    && l["residual"].is_number()
                    && l["iterations"].is_number()
            );
        }
        assert_eq!(code, 2, "a malformed line makes the exit status 2");
    }
}

#[test]
fn shape_errors_are_reported_with_the_line() {
    let (out, err, code) = run_qp(
        "sdnn",
        r#"{"A":[[1,1]],"b":[1,2],"F":[],"lower":[],"upper":[]}"#,
    );
    assert!(
        err.contains("<stdin>:1: b: expected 1 entries, got 2 entries"),
        "{err}"
    );
    assert!(out.contains("\"error\""));
    assert_eq!(code, 2);
    let (_, _, code) = run_qp("sdnn", &format!("{GOOD}\n"));
    assert_eq!(code, 0);
}

#[test]
fn type_errors_speak_the_line_format_words() {
    let lines = [
        (
            r#"{"A": 3}"#,
            "A: invalid type: integer `3`, expected a list",
        ),
        (
            r#"{"A": [["a"]], "b": [1], "F": [[1]], "lower": [0], "upper": [1]}"#,
            "A[0][0]: invalid type: string \"a\", expected a number",
        ),
        (
            r#"{"A": [[1]], "b": [1], "F": [[1]], "lower": [0], "upper": [1], "x": 1}"#,
            "unknown key `x`",
        ),
    ];
    for (line, wanted) in lines {
        let (_, err, code) = run_qp("sdnn", line);
        assert_eq!(code, 2, "{line}: {err}");
        assert!(err.contains(wanted), "{line}: {err:?} lacks {wanted:?}");
        for rust in ["sequence", "f64", "struct", "field"] {
            assert!(!err.contains(rust), "{line}: {err:?} says {rust:?}");
        }
    }
}
