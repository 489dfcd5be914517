//! QPs whose equality rows repeat or contradict each other are QPs, not malformed input:
//! a redundant row changes nothing (the same answer as without it), a contradictory one
//! is proven infeasible on the QP as posed — for every solver, in the library and in
//! `clearance qp`. The controller still treats dependent rows as "not built".

mod common;

use clearance::qp::{Qp, proves_infeasible};
use clearance::solver::samples::random_qp;
use clearance::solver::{NetworkSettings, SolverKind, Status};
use common::pa10;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// `qp` with one more equality row: `w`-weighted sum of its rows, right-hand side the
/// same sum plus `shift` (0: redundant; otherwise contradictory).
fn with_combination(qp: &Qp, w: &[f64], shift: f64) -> Qp {
    let (m, n) = (qp.m(), qp.n());
    let mut a = DMatrix::zeros(m + 1, n);
    a.rows_mut(0, m).copy_from(&qp.a);
    let mut b = DVector::zeros(m + 1);
    b.rows_mut(0, m).copy_from(&qp.b);
    for (i, wi) in w.iter().enumerate() {
        for j in 0..n {
            a[(m, j)] += wi * qp.a[(i, j)];
        }
        b[m] += wi * qp.b[i];
    }
    b[m] += shift;
    Qp::new(a, b, qp.f.clone(), qp.lower.clone(), qp.upper.clone())
        .and_then(|q| q.with_cost(qp.cost.clone(), qp.linear.clone()))
        .expect("a QP with a dependent row is a valid QP")
}

#[test]
fn a_redundant_row_gives_the_answer_without_it_and_a_contradictory_one_a_proof() {
    let robot = pa10();
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut compared = 0;
    for _ in 0..20 {
        let qp = random_qp(&robot, &mut rng, 2);
        assert!(qp.has_full_row_rank() && qp.m() == 3);
        let w = [0.5, -2.0, 1.25];
        let redundant = with_combination(&qp, &w, 0.0);
        let contradictory = with_combination(&qp, &w, 0.3);
        assert!(!redundant.has_full_row_rank());
        for kind in SolverKind::ALL {
            let settings = NetworkSettings::default();
            let plain = kind.build(settings).solve(&qp);
            let with_copy = kind.build(settings).solve(&redundant);
            if plain.report.status == Status::Solved {
                assert_eq!(with_copy.report.status, Status::Solved, "{kind}");
                let gap = (&plain.x - &with_copy.x).amax();
                assert!(gap < 1e-6, "{kind}: redundant row moved x by {gap}");
                // Checked on the QP with the extra row: it holds too.
                assert!(redundant.violation(&with_copy.x) < 1e-6, "{kind}");
                compared += 1;
            }
            let bad = kind.build(settings).solve(&contradictory);
            assert_eq!(bad.report.status, Status::Infeasible, "{kind}");
            let proof = bad
                .certificate
                .expect("an infeasible answer carries its proof");
            // Proven here again, on the QP as posed.
            assert!(proves_infeasible(&contradictory, &proof), "{kind}");
        }
    }
    assert!(compared >= 30, "only {compared} solved pairs compared");
}

#[test]
fn the_controller_still_does_not_build_dependent_rows() {
    // eq. 2 on the paper world stacks 9 equality rows on 7 joints: every step not built.
    let w = clearance::World::load_with(
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml"),
        &[
            "controller.scheme=equality".to_string(),
            "sim.duration=0.5".to_string(),
        ],
    )
    .unwrap();
    let s = clearance::run(&w, None).unwrap();
    assert_eq!(s.not_built_steps, s.steps, "{s:?}");
}

/// `clearance qp --solver SOLVER` on `input`: (stdout lines, exit code).
fn qp_cli(solver: &str, input: &str) -> (Vec<serde_json::Value>, i32) {
    let (out, _, code) = common::clearance_qp(solver, input);
    let lines = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    (lines, code)
}

#[test]
fn clearance_qp_answers_repeated_and_contradictory_rows_with_exit_0() {
    let input = [
        // a repeated row, a doubled one, three rows on two variables: solved
        r#"{"A": [[1, 0], [1, 0]], "b": [1, 1], "F": [[0, 1]], "lower": [0], "upper": [null]}"#,
        r#"{"A": [[1, 0], [2, 0]], "b": [1, 2]}"#,
        r#"{"A": [[1, 1], [1, -1], [2, 0]], "b": [1, 0, 1]}"#,
        r#"{"A": [[0, 0]], "b": [0]}"#,
        // the same rows with right-hand sides that disagree: infeasible
        r#"{"A": [[1, 0], [1, 0]], "b": [1, 2], "F": [[0, 1]], "lower": [0], "upper": [null]}"#,
        r#"{"A": [[1, 1], [1, -1], [2, 0]], "b": [1, 0, 3]}"#,
        r#"{"A": [[0, 0]], "b": [1]}"#,
    ]
    .join("\n");
    let expected = [
        ("solved", Some([1.0, 0.0])),
        ("solved", Some([1.0, 0.0])),
        ("solved", Some([0.5, 0.5])),
        ("solved", Some([0.0, 0.0])),
        ("infeasible", None),
        ("infeasible", None),
        ("infeasible", None),
    ];
    for solver in ["sdnn", "dnn", "clarabel"] {
        let (lines, code) = qp_cli(solver, &input);
        assert_eq!(code, 0, "{solver}: {lines:?}");
        assert_eq!(lines.len(), expected.len(), "{solver}");
        for (line, (status, x)) in lines.iter().zip(expected) {
            assert_eq!(line["status"], status, "{solver}: {line}");
            if let Some(x) = x {
                for (got, want) in line["x"].as_array().unwrap().iter().zip(x) {
                    let got = got.as_f64().unwrap();
                    assert!((got - want).abs() < 1e-5, "{solver}: {line}");
                }
            }
        }
    }
}
