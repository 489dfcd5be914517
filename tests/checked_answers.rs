//! Every solver's answer is checked on the QP as posed: a claimed solution must satisfy
//! every row, a claimed infeasibility must come with a proof. The QPs here are the
//! audit's (issue "No answer taken on trust"), each worked out by hand.

use clearance::qp::{Multipliers, Qp};
use clearance::solver::{
    Checked, NetworkSettings, Solution, SolveReport, Solver, SolverKind, Status,
};
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

const INF: f64 = f64::INFINITY;

/// min ½‖x‖² over two variables with two rows F x ∈ [lower, upper], no equality.
fn two_rows(f: [f64; 4], lower: [f64; 2], upper: [f64; 2]) -> Qp {
    Qp::new(
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DMatrix::from_row_slice(2, 2, &f),
        DVector::from_row_slice(&lower),
        DVector::from_row_slice(&upper),
    )
    .unwrap()
}

/// Largest bound excess of x on the rows, written out (no library code).
fn excess(qp: &Qp, x: &DVector<f64>) -> f64 {
    (0..qp.p())
        .map(|i| {
            let v: f64 = (0..qp.n()).map(|j| qp.f[(i, j)] * x[j]).sum();
            (qp.lower[i] - v).max(v - qp.upper[i]).max(0.0)
        })
        .fold(0.0, f64::max)
}

#[test]
fn no_solver_calls_a_feasible_qp_infeasible_or_an_infeasible_one_solved() {
    // x₁ + x₂ ≥ 1, x₁ + (1 + 1e-6) x₂ ≤ 0: feasible (x = (2e6 + 1, −2e6) satisfies both),
    // no row bounds x₁ or x₂ alone. x₁ + x₂ ≥ 1e7, x₁ − x₂ ≤ 0: feasible (x = (5e6, 5e6)
    // is its optimum). x₁ + x₂ ≥ 1, x₁ + x₂ ≤ 0: infeasible.
    let near = two_rows([1.0, 1.0, 1.0, 1.0 + 1e-6], [1.0, -INF], [INF, 0.0]);
    let far = two_rows([1.0, 1.0, 1.0, -1.0], [1e7, -INF], [INF, 0.0]);
    let empty = two_rows([1.0, 1.0, 1.0, 1.0], [1.0, -INF], [INF, 0.0]);
    assert_eq!(
        excess(&near, &DVector::from_vec(vec![2e6 + 1.0, -2e6])),
        0.0
    );
    assert_eq!(excess(&far, &DVector::from_vec(vec![5e6, 5e6])), 0.0);
    for kind in SolverKind::ALL {
        for (name, qp, feasible) in [
            ("near", &near, true),
            ("far", &far, true),
            ("empty", &empty, false),
        ] {
            let s = kind.build(NetworkSettings::default()).solve(qp);
            let at = format!("{kind} on {name}: {:?}", s.report);
            match s.report.status {
                Status::Solved => {
                    assert!(feasible, "{at}");
                    // within the check's 1e-6 per unit row norm, scaled up past ‖x‖ = 1000
                    let allowed = 1e-6 * (1.0 + 1e-3 * (s.x.amax() - 1000.0).max(0.0));
                    assert!(
                        excess(qp, &s.x) <= allowed * 2f64.sqrt(),
                        "{at} x = {}",
                        s.x
                    );
                }
                Status::Infeasible => assert!(!feasible, "{at}"),
                Status::NotConverged => assert!(feasible, "an infeasible QP is proven: {at}"),
                Status::NotBuilt | Status::NoQp => panic!("{at}"),
            }
        }
    }
    // What each gives today: the networks solve `far` and prove `empty`; Clarabel solves
    // `near`, proves `empty`, and claims `far` infeasible — a claim the check refuses.
    let clarabel = SolverKind::Clarabel
        .build(NetworkSettings::default())
        .solve(&far);
    assert_eq!(clarabel.report.claimed, Status::Infeasible);
    assert_eq!(clarabel.report.status, Status::NotConverged);
    let near_x = SolverKind::Clarabel
        .build(NetworkSettings::default())
        .solve(&near);
    assert_eq!(near_x.report.status, Status::Solved, "{:?}", near_x.report);
    for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
        let s = kind.build(NetworkSettings::default()).solve(&far);
        assert_eq!(s.report.status, Status::Solved, "{kind}");
        assert!(
            (s.x[0] - 5e6).abs() < 1e-3 && (s.x[1] - 5e6).abs() < 1e-3,
            "{kind}: {}",
            s.x
        );
        let s = kind.build(NetworkSettings::default()).solve(&empty);
        assert_eq!(s.report.status, Status::Infeasible, "{kind}");
    }
}

/// A solver that answers whatever it is told to, and counts its resets.
#[derive(Debug)]
struct Liar {
    answer: DVector<f64>,
    status: Status,
    certificate: Option<Multipliers>,
    resets: Arc<AtomicUsize>,
}

impl Solver for Liar {
    fn name(&self) -> &'static str {
        "liar"
    }
    fn solve(&mut self, _qp: &Qp) -> Solution {
        let mut report = SolveReport::without_solve(self.status);
        report.iterations = 7;
        Solution {
            x: self.answer.clone(),
            report,
            multipliers: None,
            certificate: self.certificate.clone(),
        }
    }
    fn reset(&mut self) {
        self.resets.fetch_add(1, Ordering::SeqCst);
    }
}

/// A checked liar, and its reset count.
fn liar(
    x: [f64; 2],
    status: Status,
    certificate: Option<Multipliers>,
) -> (Checked, Arc<AtomicUsize>) {
    let resets = Arc::new(AtomicUsize::new(0));
    let inner = Liar {
        answer: DVector::from_row_slice(&x),
        status,
        certificate,
        resets: resets.clone(),
    };
    (Checked::new(Box::new(inner)), resets)
}

#[test]
fn a_claim_the_check_refuses_becomes_not_converged_and_drops_the_solvers_state() {
    // min ½‖x‖² s.t. 1 ≤ x₁ + x₂ ≤ 2 (and nothing else).
    let qp = two_rows([1.0, 1.0, 1.0, -1.0], [1.0, -INF], [2.0, INF]);
    // x = (0.5, 0.5) satisfies the rows: a claimed solution is kept, the state too.
    let (mut ok, resets) = liar([0.5, 0.5], Status::Solved, None);
    let s = ok.solve(&qp);
    assert_eq!(
        (s.report.claimed, s.report.status),
        (Status::Solved, Status::Solved)
    );
    assert!(!s.report.rejected());
    assert_eq!(resets.load(Ordering::SeqCst), 0);
    // x = (0.3, 0.3) misses x₁ + x₂ ≥ 1 by 0.4 (0.4/√2 from the row's set): refused,
    // and the solver's state dropped.
    let (mut bad, resets) = liar([0.3, 0.3], Status::Solved, None);
    let s = bad.solve(&qp);
    assert_eq!(
        (s.report.claimed, s.report.status),
        (Status::Solved, Status::NotConverged)
    );
    assert!(s.report.rejected());
    assert!(
        (s.report.violation - 0.4 / 2f64.sqrt()).abs() < 1e-15,
        "{:?}",
        s.report
    );
    assert_eq!(s.report.iterations, 7, "the solver's own figures are kept");
    assert_eq!(resets.load(Ordering::SeqCst), 1);
    // A claimed infeasibility without a proof is refused; with a wrong one too.
    let (mut w, _) = liar([0.0, 0.0], Status::Infeasible, None);
    assert_eq!(w.solve(&qp).report.status, Status::NotConverged);
    // μ = (1, 0): gap = 1·1 = 1, r = (1, 1), and no row bounds x₁ or x₂ alone: no proof.
    let wrong = Multipliers {
        equality: DVector::zeros(0),
        inequality: DVector::from_vec(vec![1.0, 0.0]),
    };
    let (mut w, _) = liar([0.0, 0.0], Status::Infeasible, Some(wrong));
    assert_eq!(w.solve(&qp).report.status, Status::NotConverged);
    // On 1 ≤ x₁ + x₂ ≤ 0.5 (empty) the exact ray μ = (1, −1) on the row's two sides is
    // not expressible with one row; with the row written twice it is, and is kept.
    let empty = two_rows([1.0, 1.0, 1.0, 1.0], [1.0, -INF], [INF, 0.5]);
    let proof = Multipliers {
        equality: DVector::zeros(0),
        inequality: DVector::from_vec(vec![1.0, -1.0]),
    };
    let (mut w, resets) = liar([0.0, 0.0], Status::Infeasible, Some(proof.clone()));
    let s = w.solve(&empty);
    assert_eq!(s.report.status, Status::Infeasible);
    assert_eq!(s.certificate, Some(proof));
    assert_eq!(resets.load(Ordering::SeqCst), 0);
}

#[test]
fn the_controller_qps_that_fooled_the_sdnn_are_proven_infeasible() {
    // tests/data/README.md says where these come from: an LP calls each infeasible.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/sdnn_fooled.jsonl"
    ))
    .unwrap();
    let qps: Vec<Qp> = text
        .lines()
        .map(|l| {
            serde_json::from_str::<clearance::solver::QpJson>(l)
                .unwrap()
                .to_qp()
                .unwrap()
        })
        .collect();
    assert_eq!(qps.len(), 60);
    // The controller's settings at dt 5 ms, ε = 1e-6: 5000 network steps per period.
    let settings = NetworkSettings {
        max_iterations: 5000,
        ..NetworkSettings::default()
    };
    for (k, qp) in qps.iter().enumerate() {
        // The SDNN itself no longer claims a solution...
        let own = SolverKind::Sdnn.build_unchecked(settings).solve(qp);
        assert_ne!(own.report.status, Status::Solved, "line {}", k + 1);
        // ...and every solver, checked, proves the QP infeasible.
        for kind in SolverKind::ALL {
            let s = kind.build(settings).solve(qp);
            assert_eq!(
                s.report.status,
                Status::Infeasible,
                "line {}, {kind}",
                k + 1
            );
            assert!(!s.report.rejected(), "line {}, {kind}", k + 1);
        }
    }
}

#[test]
fn a_row_in_the_span_of_the_task_rows_is_decided_before_the_network_runs() {
    // min ½‖x‖² s.t. x₁ = 1 (the "task") and x₁ ≥ c (an "obstacle row" the task fixes):
    // c = 0.5 is implied (x = (1, 0)); c = 2 is infeasible, proven by λ = −1, μ = 1
    // (r = 0 exactly, gap = −1 + 2 = 1) without a network step.
    let qp = |c: f64| {
        Qp::new(
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DVector::from_vec(vec![1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DVector::from_vec(vec![c]),
            DVector::from_vec(vec![INF]),
        )
        .unwrap()
    };
    for kind in [SolverKind::Sdnn, SolverKind::Dnn, SolverKind::Clarabel] {
        let s = kind.build(NetworkSettings::default()).solve(&qp(0.5));
        assert_eq!(s.report.status, Status::Solved, "{kind}");
        assert!(
            (s.x[0] - 1.0).abs() < 1e-12 && s.x[1].abs() < 1e-12,
            "{kind}: {}",
            s.x
        );
        let s = kind.build(NetworkSettings::default()).solve(&qp(2.0));
        assert_eq!(s.report.status, Status::Infeasible, "{kind}");
    }
    let s = SolverKind::Sdnn
        .build(NetworkSettings::default())
        .solve(&qp(2.0));
    assert_eq!(s.report.iterations, 0, "decided before the network");
    let proof = s.certificate.unwrap();
    assert_eq!(proof.inequality[0], 1.0);
    assert_eq!(proof.equality[0], -1.0);
}

#[test]
fn no_answer_is_rejected_in_any_bundled_world_under_any_scheme() {
    // The check stands between every solver and the motors; after the SDNN's fixes it
    // should have nothing to reject on the controller's own QPs (eq. (2)'s six task and
    // escape rows left W2's box rows in their span, eq. (6)'s sign rows the tool's).
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut worlds: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    worlds.sort();
    assert!(worlds.len() >= 10);
    for path in &worlds {
        for scheme in ["inequality", "damper", "sign", "equality", "none"] {
            let sets = [format!("controller.scheme={scheme}")];
            let world = clearance::World::load_with(path, &sets).unwrap();
            let s = clearance::run(&world, None).unwrap();
            assert_eq!(
                s.rejected_answers,
                0,
                "{} with {scheme}: {} not converged",
                path.display(),
                s.not_converged_steps
            );
        }
    }
}
