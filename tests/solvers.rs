//! The three solvers on random QPs of the paper's sizes: agreement with Clarabel,
//! constraint satisfaction, infeasibility reports, and warm start.

mod common;

use common::pa10;

use clearance::qp::{Qp, QpError};
use clearance::robot::Robot;
use clearance::solver::samples::{self, random_qp};
use clearance::solver::{NetworkSettings, SolverKind, Status};
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn settings() -> NetworkSettings {
    NetworkSettings {
        max_iterations: 200_000,
        ..NetworkSettings::default()
    }
}

/// Eq. (8) as it stands: no polish, no momentum, the default tolerance and cap.
fn plain() -> NetworkSettings {
    NetworkSettings {
        polish: false,
        momentum: false,
        ..NetworkSettings::default()
    }
}

/// min ½‖x‖² subject to F x ≥ `lower` only: no equality, no upper bound.
fn bounded_below(f: DMatrix<f64>, lower: &[f64]) -> Qp {
    let (n, p) = (f.ncols(), f.nrows());
    Qp::new(
        DMatrix::zeros(0, n),
        DVector::zeros(0),
        f,
        DVector::from_row_slice(lower),
        DVector::from_element(p, f64::INFINITY),
    )
    .unwrap()
}

/// The step-count tests' QP: three unit rows in the x–y plane at 0°, 60° and −60°
/// (G = F Fᵀ has eigenvalues 1.5, 1.5 and 0, and Gershgorin bound 2), each bounded
/// below only, by 1, 1.2 and −0.3.
fn plane_qp() -> Qp {
    let h = 3f64.sqrt() / 2.0;
    let f = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.5, h, 0.0, 0.5, -h, 0.0]);
    bounded_below(f, &[1.0, 1.2, -0.3])
}

#[test]
fn networks_agree_with_clarabel_on_1000_random_qps() {
    let robot = pa10();
    let mut rng = ChaCha8Rng::seed_from_u64(2007);
    let mut clarabel = SolverKind::Clarabel.build(settings());
    let mut nets = [
        SolverKind::Sdnn.build(settings()),
        SolverKind::Dnn.build(settings()),
    ];
    let mut worst = [0.0_f64; 2];
    let mut active_rows = 0;
    for k in 0..1000 {
        let qp = random_qp(&robot, &mut rng, k % 9);
        let reference = clarabel.solve(&qp);
        assert_eq!(
            reference.report.status,
            Status::Solved,
            "clarabel on QP {k}"
        );
        let fx = &qp.f * &reference.x;
        active_rows += (0..qp.p())
            .filter(|&i| (fx[i] - qp.lower[i]).abs() < 1e-7)
            .count();
        for (s, solver) in nets.iter_mut().enumerate() {
            let got = solver.solve(&qp);
            assert_eq!(
                got.report.status,
                Status::Solved,
                "{} on QP {k}: {:?}",
                solver.name(),
                got.report
            );
            let dx = (&got.x - &reference.x).amax();
            worst[s] = worst[s].max(dx);
            assert!(
                dx < 1e-6,
                "{} on QP {k}: |x - x_clarabel| = {dx:e}",
                solver.name()
            );
            let v = qp.violation(&got.x);
            assert!(v < 1e-8, "{} on QP {k}: violation {v:e}", solver.name());
        }
    }
    // The set must exercise active constraints, or agreement would prove little.
    assert!(
        active_rows > 500,
        "only {active_rows} active rows in 1000 QPs"
    );
    eprintln!(
        "worst |x - x_clarabel|: sdnn {:e}, dnn {:e}",
        worst[0], worst[1]
    );
}

fn infeasible_qps(robot: &Robot) -> Vec<(&'static str, Qp)> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let base = random_qp(robot, &mut rng, 2);
    let n = base.n();
    let mut out = Vec::new();
    // two obstacle rows that contradict each other
    let mut qp = base.clone();
    let r = qp.f.row(0).clone_owned();
    qp.f.row_mut(1).copy_from(&(-&r));
    qp.lower[0] = 0.05;
    qp.lower[1] = 0.05;
    out.push((
        "contradicting rows",
        Qp::new(qp.a, qp.b, qp.f, qp.lower, qp.upper).unwrap(),
    ));
    // an obstacle row beyond what the rate limits allow
    let mut qp = base.clone();
    let reach: f64 = (0..n).map(|j| qp.f[(0, j)].abs() * qp.upper[2 + j]).sum();
    qp.lower[0] = 2.0 * reach;
    out.push((
        "unreachable row",
        Qp::new(qp.a, qp.b, qp.f, qp.lower, qp.upper).unwrap(),
    ));
    // a task velocity beyond the rate limits
    let qp = base.clone();
    let b = &qp.b * 1000.0;
    out.push((
        "task too fast",
        Qp::new(qp.a, b, qp.f, qp.lower, qp.upper).unwrap(),
    ));
    out
}

#[test]
fn constructed_infeasible_qps_are_reported_infeasible_by_all_three() {
    let robot = pa10();
    for (what, qp) in infeasible_qps(&robot) {
        for kind in SolverKind::ALL {
            let mut s = kind.build(settings());
            let got = s.solve(&qp);
            assert_eq!(
                got.report.status,
                Status::Infeasible,
                "{kind} on '{what}': {:?}",
                got.report
            );
            assert!(
                got.x.iter().all(|v| v.is_finite()),
                "{kind} on '{what}' returned NaN"
            );
            assert!(got.report.objective.is_finite());
        }
    }
}

#[test]
fn warm_start_gives_the_cold_start_answer() {
    let robot = pa10();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
        let mut warm = kind.build(settings());
        for k in 0..200 {
            let qp = random_qp(&robot, &mut rng, 2 + k % 3);
            let w = warm.solve(&qp);
            let mut cold = kind.build(settings());
            let c = cold.solve(&qp);
            assert_eq!(
                w.report.status,
                Status::Solved,
                "{kind} warm QP {k}: {:?}",
                w.report
            );
            assert_eq!(c.report.status, Status::Solved);
            let dx = (&w.x - &c.x).amax();
            assert!(dx < 1e-7, "{kind} QP {k}: warm and cold differ by {dx:e}");
        }
    }
}

#[test]
fn polish_step_changes_iterations_not_answers() {
    let robot = pa10();
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let plain = NetworkSettings {
        polish: false,
        ..settings()
    };
    let (mut with, mut without) = (0, 0);
    for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
        let mut polished = kind.build(settings());
        let mut euler = kind.build(plain);
        for k in 0..300 {
            let qp = random_qp(&robot, &mut rng, k % 9);
            let a = polished.solve(&qp);
            let b = euler.solve(&qp);
            assert_eq!(a.report.status, Status::Solved, "{kind} QP {k}");
            assert_eq!(b.report.status, Status::Solved, "{kind} QP {k}");
            let dx = (&a.x - &b.x).amax();
            assert!(dx < 1e-7, "{kind} QP {k}: polish moved x by {dx:e}");
            with += a.report.iterations;
            without += b.report.iterations;
        }
    }
    assert!(
        with * 2 < without,
        "polish saved too little: {with} vs {without} iterations"
    );
}

#[test]
fn warm_start_needs_fewer_iterations_on_a_repeated_problem() {
    let robot = pa10();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let qp = random_qp(&robot, &mut rng, 4);
    let mut s = SolverKind::Sdnn.build(settings());
    let first = s.solve(&qp).report.iterations;
    let second = s.solve(&qp).report.iterations;
    assert!(second < first.max(2), "cold {first}, warm {second}");
    s.reset();
    assert_eq!(s.solve(&qp).report.iterations, first);
}

#[test]
fn qp_validation_names_the_problem() {
    let i2 = DMatrix::identity(2, 2);
    let ok = |l: [f64; 2], u: [f64; 2]| {
        Qp::new(
            DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
            DVector::from_element(1, 1.0),
            i2.clone(),
            DVector::from_row_slice(&l),
            DVector::from_row_slice(&u),
        )
    };
    assert!(ok([-1.0, -1.0], [1.0, 1.0]).is_ok());
    assert!(matches!(
        ok([2.0, -1.0], [1.0, 1.0]),
        Err(QpError::Bounds { row: 0, .. })
    ));
    assert!(matches!(
        ok([f64::NAN, -1.0], [1.0, 1.0]),
        Err(QpError::Bounds { .. })
    ));
    let e = Qp::new(
        DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 2.0, 2.0]),
        DVector::from_element(2, 1.0),
        i2.clone(),
        DVector::from_element(2, -1.0),
        DVector::from_element(2, 1.0),
    );
    // Dependent rows are a QP (the solvers reduce them), but not one of full row rank.
    let e = e.expect("dependent equality rows are a valid QP");
    assert!(!e.has_full_row_rank());
    assert!(matches!(
        e.full_row_rank(),
        Err(QpError::RankDeficient { rows: 2, cols: 2 })
    ));
    let e = Qp::new(
        DMatrix::from_row_slice(1, 2, &[1.0, f64::NAN]),
        DVector::from_element(1, 1.0),
        i2.clone(),
        DVector::from_element(2, -1.0),
        DVector::from_element(2, 1.0),
    );
    assert_eq!(
        e.unwrap_err().to_string(),
        "A: entry 1 is NaN; expected a finite number"
    );
    let e = ok([-1.0, -1.0], [1.0, 1.0]).unwrap().with_cost(
        Some(DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0])),
        None,
    );
    assert_eq!(e, Err(QpError::NotPositiveDefinite));
}

#[test]
fn general_cost_matches_clarabel() {
    // min ½xᵀQx + qᵀx with Q ≠ I, q ≠ 0, one equality and active box rows.
    let q = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 2.0]);
    let qp = Qp::new(
        DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 1.0]),
        DVector::from_element(1, 1.0),
        DMatrix::identity(3, 3),
        DVector::from_element(3, 0.0),
        DVector::from_element(3, 0.45),
    )
    .unwrap()
    .with_cost(Some(q), Some(DVector::from_row_slice(&[-1.0, 2.0, 0.0])))
    .unwrap();
    let reference = SolverKind::Clarabel.build(settings()).solve(&qp);
    for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
        let got = kind.build(settings()).solve(&qp);
        assert_eq!(got.report.status, Status::Solved);
        assert!(
            (&got.x - &reference.x).amax() < 1e-6,
            "{kind}: {} vs {}",
            got.x,
            reference.x
        );
    }
}

#[test]
fn regression_power_iteration_started_in_the_null_space_of_g() {
    // min ½‖x‖², x₁ + x₂ = 1, x₁ ≥ 0.7: G = FMFᵀ has (1, 1) in its null space, which
    // made the step-size estimate 0 and the SDNN diverge to 1e36.
    let qp = Qp::new(
        DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
        DVector::from_element(1, 1.0),
        DMatrix::identity(2, 2),
        DVector::from_row_slice(&[0.7, -5.0]),
        DVector::from_row_slice(&[9.0, 9.0]),
    )
    .unwrap();
    for kind in SolverKind::ALL {
        let got = kind.build(settings()).solve(&qp);
        assert_eq!(got.report.status, Status::Solved, "{kind}");
        assert!(
            (got.x[0] - 0.7).abs() < 1e-8 && (got.x[1] - 0.3).abs() < 1e-8,
            "{kind}: {}",
            got.x
        );
    }
}

#[test]
fn dense_bench_sets_agree_with_clarabel_and_the_dnn_stays_under_its_cap() {
    // The QP sets benches/solvers.rs times (same seeds): cold = 200 independent QPs,
    // warm = 1000 consecutive ones. Default settings, so the DNN's cap is the bench's.
    // With 32 rows: SDNN, DNN and the unpolished SDNN within 1e-6 of Clarabel.
    let robot = pa10();
    let defaults = NetworkSettings::default();
    let unpolished = NetworkSettings {
        polish: false,
        max_iterations: 400_000,
        ..defaults
    };
    for rows in [0, 2, 8, 32] {
        let cold = samples::random_set(&robot, 42 + rows as u64, rows, 200);
        let warm = samples::sequence(&robot, 42 + rows as u64, rows, 1000, 1e-3);
        for (reset, set) in [(true, &cold), (false, &warm)] {
            let mut clarabel = SolverKind::Clarabel.build(defaults);
            let mut sdnn = SolverKind::Sdnn.build(defaults);
            let mut dnn = SolverKind::Dnn.build(defaults);
            let mut plain = SolverKind::Sdnn.build(unpolished);
            for (k, qp) in set.iter().enumerate() {
                let reference = clarabel.solve(qp);
                assert_eq!(reference.report.status, Status::Solved);
                if reset {
                    sdnn.reset();
                    dnn.reset();
                    plain.reset();
                }
                let tag = format!("{rows} rows, cold {reset}, QP {k}");
                let d = dnn.solve(qp);
                assert!(
                    d.report.iterations < defaults.max_iterations,
                    "{tag}: the DNN reached its cap"
                );
                if rows != 32 {
                    // Fewer rows: only the cap (agreement: the tests above; on the warm
                    // 8-row set Clarabel's own tolerance is the larger error, see README).
                    continue;
                }
                let s = sdnn.solve(qp);
                // The unpolished SDNN on every fourth QP: the slow one.
                let p = (k % 4 == 0).then(|| plain.solve(qp));
                for (name, got) in [
                    ("sdnn", Some(&s)),
                    ("dnn", Some(&d)),
                    ("unpolished sdnn", p.as_ref()),
                ] {
                    let Some(got) = got else { continue };
                    assert_eq!(
                        got.report.status,
                        Status::Solved,
                        "{tag}: {name} {:?}",
                        got.report
                    );
                    let dx = (&got.x - &reference.x).amax();
                    assert!(dx <= 1e-6, "{tag}: {name} |x - x_clarabel| = {dx:e}");
                }
                if let Some(p) = &p {
                    let dx = (&p.x - &s.x).amax();
                    assert!(
                        dx <= 1e-6,
                        "{tag}: polished and unpolished differ by {dx:e}"
                    );
                }
            }
        }
    }
}

#[test]
fn solvers_and_statuses_by_name() {
    for (kind, name) in SolverKind::ALL.into_iter().zip(["sdnn", "dnn", "clarabel"]) {
        assert_eq!(kind.name(), name);
        assert_eq!(kind.to_string(), name);
        assert_eq!(name.parse::<SolverKind>(), Ok(kind));
        // the solver built for a kind answers to its name
        assert_eq!(kind.build(settings()).name(), name);
    }
    assert_eq!(
        "osqp".parse::<SolverKind>(),
        Err("unknown solver 'osqp'; expected one of: sdnn, dnn, clarabel".to_string())
    );
    for (status, name) in [
        (Status::Solved, "solved"),
        (Status::Infeasible, "infeasible"),
        (Status::NotConverged, "not_converged"),
        (Status::NotBuilt, "not_built"),
    ] {
        assert_eq!(status.to_string(), name);
    }
}

#[test]
fn both_networks_warm_start_and_forget_on_reset() {
    let robot = pa10();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // 24 obstacle rows: a cold solve takes several steps (active-set changes), a warm
    // one from the same QP's equilibrium only one, so the two paths differ.
    let qp = random_qp(&robot, &mut rng, 24);
    for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
        let mut s = kind.build(settings());
        let first = s.solve(&qp);
        assert_eq!(first.report.status, Status::Solved, "{kind}");
        assert!(first.report.iterations >= 3, "{kind}: {:?}", first.report);
        // Started from the previous equilibrium, the same QP is solved at once.
        let second = s.solve(&qp);
        assert_eq!(second.report.status, Status::Solved, "{kind}");
        assert!(
            second.report.iterations < first.report.iterations.max(2),
            "{kind}: cold {}, warm {}",
            first.report.iterations,
            second.report.iterations
        );
        // reset() is a cold start again: the first solve's path, step for step.
        s.reset();
        assert_eq!(s.solve(&qp), first, "{kind} after reset");
        // So is warm_start = false, every time.
        let mut cold = kind.build(NetworkSettings {
            warm_start: false,
            ..settings()
        });
        assert_eq!(cold.solve(&qp), first, "{kind} cold");
        assert_eq!(cold.solve(&qp), first, "{kind} cold, again");
    }
}

#[test]
fn qps_with_only_equalities_or_only_inequalities() {
    // min ½‖x‖² s.t. x₀ + x₁ + x₂ = 3: x = (1, 1, 1), ½‖x‖² = 1.5 (no rows of F).
    let eq_only = Qp::new(
        DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 1.0]),
        DVector::from_element(1, 3.0),
        DMatrix::zeros(0, 3),
        DVector::zeros(0),
        DVector::zeros(0),
    )
    .unwrap();
    // min ½‖x‖² − x₀ − 4x₁ s.t. x ≤ (2, 3): unconstrained optimum (1, 4), so x = (1, 3),
    // objective ½·10 − 1 − 12 = −8 (no rows of A).
    let ineq_only = Qp::new(
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DMatrix::identity(2, 2),
        DVector::from_element(2, f64::NEG_INFINITY),
        DVector::from_row_slice(&[2.0, 3.0]),
    )
    .unwrap()
    .with_cost(None, Some(DVector::from_row_slice(&[-1.0, -4.0])))
    .unwrap();
    for kind in SolverKind::ALL {
        for (qp, x, objective) in [
            (&eq_only, vec![1.0, 1.0, 1.0], 1.5),
            (&ineq_only, vec![1.0, 3.0], -8.0),
        ] {
            let got = kind.build(settings()).solve(qp);
            assert_eq!(
                got.report.status,
                Status::Solved,
                "{kind}: {:?}",
                got.report
            );
            let dx = (&got.x - DVector::from_vec(x)).amax();
            assert!(dx < 1e-7, "{kind}: x = {}", got.x);
            assert!((got.report.objective - objective).abs() < 1e-7, "{kind}");
            assert!(got.report.residual < 1e-7, "{kind}: {:?}", got.report);
        }
    }
}

#[test]
fn an_infeasible_qp_with_one_sided_and_idle_rows_is_certified() {
    // x₀ ≥ 1 and x₀ ≤ 0 contradict each other; x₁ ≤ 5 and x₁ ≥ −5 (one-sided, their
    // other bound infinite) are never active, so their multipliers stay exactly zero;
    // the box rows −10 ≤ 2xⱼ ≤ 10 bound x. No equality rows, then one (x₀ + x₁ = 0,
    // which does not help).
    let inf = f64::INFINITY;
    let f = DMatrix::from_row_slice(
        6,
        2,
        &[1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 2.0, 0.0, 0.0, 2.0],
    );
    let lower = DVector::from_row_slice(&[1.0, -inf, -inf, -5.0, -10.0, -10.0]);
    let upper = DVector::from_row_slice(&[inf, 0.0, 5.0, inf, 10.0, 10.0]);
    let without_a = Qp::new(
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        f.clone(),
        lower.clone(),
        upper.clone(),
    )
    .unwrap();
    let with_a = Qp::new(
        DMatrix::from_row_slice(1, 2, &[1.0, 1.0]),
        DVector::zeros(1),
        f,
        lower,
        upper,
    )
    .unwrap();
    for (what, qp) in [("no equality", without_a), ("one equality", with_a)] {
        for kind in SolverKind::ALL {
            let got = kind.build(settings()).solve(&qp);
            assert_eq!(
                got.report.status,
                Status::Infeasible,
                "{kind}, {what}: {:?}",
                got.report
            );
        }
        // With the default polish the dual active set finds the contradiction and its
        // Farkas ray passes the certificate: a few changes, not the network's drift
        // window of Euler steps.
        for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
            let got = kind.build(NetworkSettings::default()).solve(&qp);
            assert_eq!(got.report.status, Status::Infeasible, "{kind}, {what}");
            assert!(
                got.report.iterations <= qp.m() + qp.p(),
                "{kind}, {what}: {} iterations",
                got.report.iterations
            );
        }
    }
}

#[test]
fn a_barely_infeasible_qp_is_certified() {
    // x₀ ≥ 1 and x₀ ≤ 1 − 1e-8 miss each other by 1e-8; the box −4 ≤ 2xⱼ ≤ 4 bounds
    // ‖x‖∞ by 2. The certificate's gap is then only about 1e-8 (above its 1e-9 floor),
    // and the drift's residual still has to fall below gap/X.
    let inf = f64::INFINITY;
    let qp = Qp::new(
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 2.0]),
        DVector::from_row_slice(&[1.0, -inf, -4.0, -4.0]),
        DVector::from_row_slice(&[inf, 1.0 - 1e-8, 4.0, 4.0]),
    )
    .unwrap();
    for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
        let got = kind.build(settings()).solve(&qp);
        assert_eq!(
            got.report.status,
            Status::Infeasible,
            "{kind}: {:?}",
            got.report
        );
    }
}

#[test]
fn the_active_set_ends_every_cold_bench_qp_in_a_few_changes() {
    // Cold from u = 0, the dual active set adds (and rarely drops) one row per change:
    // on the bench sets it should settle without the network's Euler steps, whose
    // count runs to hundreds on these QPs (README, "Active set").
    let robot = pa10();
    for rows in [2, 8, 32] {
        let set = samples::random_set(&robot, 42 + rows as u64, rows, 200);
        let mut sdnn = SolverKind::Sdnn.build(NetworkSettings::default());
        let mut iterations = Vec::new();
        for (k, qp) in set.iter().enumerate() {
            sdnn.reset();
            let s = sdnn.solve(qp);
            assert_eq!(s.report.status, Status::Solved);
            // Measured: at most 3, 10 and 16 changes for 2, 8 and 32 obstacle rows
            // (12, 17 and 42 rows in all); one change per row is the bound asserted.
            let all_rows = qp.m() + qp.p();
            assert!(
                s.report.iterations <= all_rows,
                "{rows} obstacle rows, QP {k}: {} iterations for {all_rows} rows",
                s.report.iterations
            );
            iterations.push(s.report.iterations);
        }
        // The changes are counted: with 32 obstacle rows most solves add several rows
        // (measured median 8), so the median reported is more than one.
        iterations.sort_unstable();
        if rows == 32 {
            assert!(iterations[100] >= 2, "median {}", iterations[100]);
        }
    }
}

#[test]
fn plain_euler_takes_the_steps_of_eq_8_with_the_step_one_over_1_1_lambda_max() {
    // Three unit rows in the x–y plane at 0°, 60° and −60°: G = F Fᵀ has eigenvalues
    // 1.5, 1.5 and 0 and a Gershgorin bound of 2, so the step α = τ/(1.1 λmax) = 1/1.65
    // is not capped (README: λmax over-estimated by 10 %, capped by Gershgorin). The
    // unpolished SDNN without momentum is eq. (8) by explicit Euler: integrated here
    // independently, it must take the same number of steps to the same point.
    let qp = plane_qp();
    let (f, lower, plain) = (&qp.f, &qp.lower, plain());
    let g = f * f.transpose();
    let eig = g.clone().symmetric_eigen().eigenvalues;
    let lambda = eig.max();
    assert!((lambda - 1.5).abs() < 1e-12 && eig.min().abs() < 1e-12);
    let alpha = 1.0 / (1.1 * lambda);
    // Eq. (8) with M = I, s = 0: v = G u, u ← u + α (P(v − u/α) − v), stop when
    // ‖P(v − u/α) − v‖∞ ≤ tolerance.
    let mut u = DVector::<f64>::zeros(3);
    let mut steps = 0;
    loop {
        steps += 1;
        let v = &g * &u;
        let e = DVector::from_fn(3, |i, _| (v[i] - u[i] / alpha).max(lower[i]) - v[i]);
        if e.amax() <= plain.tolerance {
            break;
        }
        u += alpha * e;
        assert!(steps < 100_000);
    }
    let x = f.transpose() * &u;
    let s = SolverKind::Sdnn.build(plain).solve(&qp);
    assert_eq!(s.report.status, Status::Solved);
    assert_eq!(
        s.report.iterations, steps,
        "eq. (8) by hand took {steps} steps"
    );
    assert!((&s.x - &x).amax() < 1e-9, "{} vs {x}", s.x);
}

#[test]
fn at_its_cap_the_network_stops_after_exactly_that_many_steps() {
    // The QP of the eq. (8) test takes 59 plain Euler steps; capped at 5 it must stop
    // after 5, unconverged, with a finite x.
    let qp = plane_qp();
    for kind in [SolverKind::Sdnn, SolverKind::Dnn] {
        let capped = NetworkSettings {
            max_iterations: 5,
            ..plain()
        };
        let s = kind.build(capped).solve(&qp);
        assert_eq!(s.report.status, Status::NotConverged, "{kind}");
        assert_eq!(s.report.iterations, 5, "{kind}");
        assert!(s.x.iter().all(|v| v.is_finite()), "{kind}");
    }
}

#[test]
fn a_row_violated_by_just_over_half_the_tolerance_is_added_by_the_active_set() {
    // x₁ ≥ 1, x₂ ≥ 1.5e-10 and (x₁ + x₂)/√2 ≥ 0.5, minimizing ½‖x‖². The cold start's
    // pattern (all three clipped) has a singular block, so the active set solves it:
    // it adds x₁ ≥ 1 (violated by 1), then x₂ ≥ 1.5e-10 (violated by 1.5 × the
    // tolerance 1e-10, more than its threshold of half the tolerance): two changes,
    // two iterations, x = (1, 1.5e-10) on both bounds.
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let f = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, r, r]);
    let qp = bounded_below(f, &[1.0, 1.5e-10, 0.5]);
    let s = SolverKind::Sdnn
        .build(NetworkSettings::default())
        .solve(&qp);
    assert_eq!(s.report.status, Status::Solved);
    assert_eq!(s.report.iterations, 2);
    assert!(
        (s.x[0] - 1.0).abs() < 1e-15 && (s.x[1] - 1.5e-10).abs() < 1e-20,
        "{}",
        s.x
    );
}

#[test]
fn a_row_nearly_in_the_equalities_span_is_scaled_to_the_others_pace() {
    // x₁ = 0; r₁ = (cos φ, sin φ, 0) with sin φ = 0.03, r₁·x ≥ 0.01; x₃ ≥ 0.5. In the
    // metric of M (the projection onto x₁ = 0) r₁ has norm 0.03 and r₂ norm 1; scaled
    // to unit length both, G = I, Gershgorin caps the step at α = 1, and plain Euler
    // puts u on its bounds in one step and confirms in the second. Unscaled, r₁'s mode
    // would move 0.03² as fast as r₂'s.
    let sin = 0.03f64;
    let cos = (1.0 - sin * sin).sqrt();
    let qp = Qp::new(
        DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]),
        DVector::zeros(1),
        DMatrix::from_row_slice(2, 3, &[cos, sin, 0.0, 0.0, 0.0, 1.0]),
        DVector::from_vec(vec![0.01, 0.5]),
        DVector::from_element(2, f64::INFINITY),
    )
    .unwrap();
    let s = SolverKind::Sdnn.build(plain()).solve(&qp);
    assert_eq!(s.report.status, Status::Solved);
    assert_eq!(s.report.iterations, 2);
    let x = [0.0, 0.01 / sin, 0.5];
    for (j, x) in x.iter().enumerate() {
        assert!((s.x[j] - x).abs() < 1e-12, "{}", s.x);
    }
}

#[test]
fn a_start_pattern_within_the_tolerance_in_x_but_not_in_the_residual_is_refused() {
    // x₁ ≥ 1 and r·x ≥ ε with r = (½, √3/2), ε = ½ − 0.6e-10, minimizing ½‖x‖²: the
    // optimum is x = (1, 0) (r·x = ½ ≥ ε, row 2 idle). The cold start clips both rows;
    // their exact point has y₂ = (ε − ½)/(1 − ¼) = −0.8e-10 (a wrong-signed state), so
    // its residual |y₂|/α with the start's step α = 1/Gershgorin = 1/1.5 is 1.2e-10,
    // above the tolerance 1e-10: refused, although x moves by less than 1e-10. The
    // active set then gives (1, 0) exactly.
    let h = 3f64.sqrt() / 2.0;
    let f = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.5, h]);
    let qp = bounded_below(f, &[1.0, 0.5 - 0.6e-10]);
    let s = SolverKind::Sdnn
        .build(NetworkSettings::default())
        .solve(&qp);
    assert_eq!(s.report.status, Status::Solved);
    assert!(
        (s.x[0] - 1.0).abs() < 1e-14 && s.x[1].abs() < 1e-14,
        "{}",
        s.x
    );
}

#[test]
fn a_warm_start_keeps_a_row_clipped_by_its_state_in_units_of_the_step() {
    // Rows e₁ and r = (½, √3/2) (G = [1 ½; ½ 1], Gershgorin 1.5, the start's step
    // α = 1/1.5), minimizing ½‖x‖². First x₁ ≥ 1, r·x ≥ 1.3: both active, u = G⁻¹(1, 1.3)
    // = (0.35, 0.8)/0.75. Then r·x ≥ 0.55: the warm start's v = (1, 1.3) and row 2's
    // w = v₂ − u₂/α = 1.3 − 1.6 = −0.3 < 0.55, so both rows stay clipped, which is the
    // new optimum's pattern (u = (0.725, 0.05)/0.75 > 0): one iteration. (Scaled any
    // other way, e.g. u₂·α, w₂ = 0.59 would free row 2 and the active set would take
    // two changes.)
    let h = 3f64.sqrt() / 2.0;
    let f = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.5, h]);
    let qp = |second: f64| bounded_below(f.clone(), &[1.0, second]);
    let mut sdnn = SolverKind::Sdnn.build(NetworkSettings::default());
    for (second, iterations) in [(1.3, 1), (0.55, 1)] {
        let s = sdnn.solve(&qp(second));
        assert_eq!(s.report.status, Status::Solved, "{second}");
        assert_eq!(s.report.iterations, iterations, "{second}");
        let u = DVector::from_vec(vec![1.0 - 0.5 * second, second - 0.5]) / 0.75;
        let x = f.transpose() * u;
        assert!((&s.x - &x).amax() < 1e-12, "{second}: {} vs {x}", s.x);
    }
}

#[test]
fn accelerated_euler_takes_the_steps_of_nesterov_with_restarts() {
    // The QP of the eq. (8) test, unpolished with momentum: y ← next + β (next − u),
    // β = (t − 1)/t', t' = (1 + √(1 + 4t²))/2, restarted at t = 1 whenever the step and
    // the momentum disagree ((y − next)·(next − u) > 0). Integrated here
    // independently: the same number of steps, to the same point.
    let qp = plane_qp();
    let (f, lower) = (&qp.f, &qp.lower);
    let g = f * f.transpose();
    let alpha = 1.0 / (1.1 * 1.5);
    let tolerance = NetworkSettings::default().tolerance;
    let (mut u, mut t) = (DVector::<f64>::zeros(3), 1.0_f64);
    let mut y = u.clone();
    let (mut steps, mut restarts, mut carried) = (0, 0, 0);
    loop {
        steps += 1;
        let v = &g * &y;
        let e = DVector::from_fn(3, |i, _| (v[i] - y[i] / alpha).max(lower[i]) - v[i]);
        if e.amax() <= tolerance {
            break;
        }
        let next = &y + alpha * &e;
        if (&y - &next).dot(&(&next - &u)) > 0.0 {
            t = 1.0;
            restarts += 1;
        }
        let t_next = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
        let beta = (t - 1.0) / t_next;
        if beta > 0.0 {
            carried += 1;
        }
        y = &next + beta * (&next - &u);
        u = next;
        t = t_next;
        assert!(steps < 100_000);
    }
    assert!(
        restarts > 0 && carried > 0,
        "{restarts} restarts, {carried} with momentum"
    );
    let accelerated = NetworkSettings {
        momentum: true,
        ..plain()
    };
    let s = SolverKind::Sdnn.build(accelerated).solve(&qp);
    assert_eq!(s.report.status, Status::Solved);
    assert_eq!(s.report.iterations, steps, "by hand: {steps} steps");
    let x = f.transpose() * &y;
    assert!((&s.x - &x).amax() < 1e-9, "{} vs {x}", s.x);
}

#[test]
fn a_diverging_network_is_certified_at_the_first_window_whose_drift_is_a_ray() {
    // x₁ + x₂ ≥ 1 and x₁ + x₂ ≤ 0 as two rows, unpolished, without momentum: the rows
    // normalized, G = [1 1; 1 1], α = 1/min(1.1 · 2, Gershgorin 2) = ½. From u = 0 the
    // steps go to (½, 0), then (¾, −¼), then on by (¼, −¼) each (v stays at ½). The
    // drift is checked every 256 steps: the first window's, (64.25, −63.75), leaves
    // r = Fᵀμ ≠ 0 (also as the fraction 255/257), and no row bounds x₁ or x₂ alone, so
    // it proves nothing; the second's, (64, −64), is the exact ray μ ∝ (1, −1), r = 0:
    // infeasible after 512 steps.
    let one_to = |hi: f64| {
        Qp::new(
            DMatrix::zeros(0, 2),
            DVector::zeros(0),
            DMatrix::from_element(2, 2, 1.0),
            DVector::from_vec(vec![1.0, f64::NEG_INFINITY]),
            DVector::from_vec(vec![f64::INFINITY, hi]),
        )
        .unwrap()
    };
    let mut sdnn = SolverKind::Sdnn.build(plain());
    let s = sdnn.solve(&one_to(0.0));
    assert_eq!(s.report.status, Status::Infeasible);
    assert_eq!(s.report.iterations, 512);
    // The diverged state is dropped: the next solve (1 ≤ x₁ + x₂ ≤ 2, the same rows)
    // starts from zero, as a new solver's does, not from (128.25, −127.75).
    let feasible = one_to(2.0);
    let after = sdnn.solve(&feasible);
    let fresh = SolverKind::Sdnn.build(plain()).solve(&feasible);
    assert_eq!(after.report.status, Status::Solved);
    assert_eq!(after.report.iterations, fresh.report.iterations);
    assert!((after.x[0] - 0.5).abs() < 1e-9, "{}", after.x);
    // With one variable the same two rows bound x by themselves (x ≥ 1, x ≤ 0: an empty
    // box), so the first window's inexact drift is already a proof: 256 steps.
    let one_variable = Qp::new(
        DMatrix::zeros(0, 1),
        DVector::zeros(0),
        DMatrix::from_element(2, 1, 1.0),
        DVector::from_vec(vec![1.0, f64::NEG_INFINITY]),
        DVector::from_vec(vec![f64::INFINITY, 0.0]),
    )
    .unwrap();
    let s = SolverKind::Sdnn.build(plain()).solve(&one_variable);
    assert_eq!(s.report.status, Status::Infeasible);
    assert_eq!(s.report.iterations, 256);
}

#[test]
fn clarabel_reports_its_own_dual_residual_when_it_exceeds_the_violation() {
    // min ½‖x‖² with x₁ + x₂ ≥ 1 and x₁ − x₂ ≤ 0.2, solved once through the wrapper and
    // once by Clarabel directly (same rows: −F x + s = −ξ⁻, F x + s = ξ⁺, s ≥ 0, same
    // tolerances): the reported residual is Clarabel's own dual residual, which here
    // exceeds the constraint violation of x (worked out here), the check's figure.
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
    let qp = Qp::new(
        DMatrix::zeros(0, 2),
        DVector::zeros(0),
        DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, -1.0]),
        DVector::from_vec(vec![1.0, f64::NEG_INFINITY]),
        DVector::from_vec(vec![f64::INFINITY, 0.2]),
    )
    .unwrap();
    let got = SolverKind::Clarabel.build(settings()).solve(&qp);
    assert_eq!(got.report.status, Status::Solved);
    let p = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
    // the wrapper's rows, in its order: −(x₁ + x₂) ≤ −1, then x₁ − x₂ ≤ 0.2
    let a = CscMatrix::new(
        2,
        2,
        vec![0, 2, 4],
        vec![0, 1, 0, 1],
        vec![-1.0, 1.0, -1.0, -1.0],
    );
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .max_iter(200)
        .build()
        .unwrap();
    let cones = [SupportedConeT::NonnegativeConeT(2)];
    let mut direct =
        DefaultSolver::new(&p, &[0.0, 0.0], &a, &[-1.0, 0.2], &cones, settings).unwrap();
    direct.solve();
    let x = &direct.solution.x;
    assert!(
        (x[0] - got.x[0]).abs() < 1e-12 && (x[1] - got.x[1]).abs() < 1e-12,
        "{x:?} vs {}",
        got.x
    );
    let violation = (1.0 - (x[0] + x[1])).max(x[0] - x[1] - 0.2).max(0.0);
    let dual = direct.solution.r_dual.abs();
    assert!(
        dual > violation,
        "dual residual {dual:e}, violation {violation:e}"
    );
    assert_eq!(got.report.residual, dual);
    // the check's violation is per row norm: the first row's |1 − (x₁ + x₂)|/√2 at most
    let per_norm = (1.0 - (x[0] + x[1])).max(0.0) / 2f64.sqrt();
    let second = (x[0] - x[1] - 0.2).max(0.0) / 2f64.sqrt();
    assert!((got.report.violation - per_norm.max(second)).abs() < 1e-18);
}
