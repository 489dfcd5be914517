//! The SDNN as the paper integrates it (eq. 8 by explicit Euler, no momentum, no polish,
//! at most dt/ε steps per control period): the same answers as the polished solver on
//! the bench QP sets, and the paper world run that way reporting its iteration figures.

mod common;

use common::pa10;

use clearance::run::run;
use clearance::solver::samples;
use clearance::solver::{NetworkSettings, Sdnn, Solver, Status};
use clearance::world::World;

#[test]
fn polished_and_plain_euler_sdnn_agree_on_the_bench_sets() {
    let robot = pa10();
    let plain = NetworkSettings {
        momentum: false,
        polish: false,
        max_iterations: 400_000,
        ..NetworkSettings::default()
    };
    for rows in [0, 2, 8] {
        let set = samples::random_set(&robot, 11, rows, 40);
        let seq = samples::sequence(&robot, 12, rows, 200, 1e-3);
        for (cold, qps) in [(true, &set), (false, &seq)] {
            let (mut a, mut b) = (Sdnn::new(NetworkSettings::default()), Sdnn::new(plain));
            let mut worst = 0.0_f64;
            for qp in qps.iter() {
                if cold {
                    a.reset();
                    b.reset();
                }
                let (x, y) = (a.solve(qp), b.solve(qp));
                assert_eq!(x.report.status, Status::Solved, "{rows} rows");
                assert_eq!(y.report.status, Status::Solved, "{rows} rows, plain Euler");
                worst = worst.max((&x.x - &y.x).amax());
            }
            assert!(
                worst <= 1e-6,
                "{rows} rows, cold {cold}: differ by {worst:e}"
            );
        }
    }
}

#[test]
fn the_paper_world_with_the_network_proper_reports_its_iterations() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let net = World::load(format!("{dir}/paper_circle_network.toml")).unwrap();
    assert!(!net.controller.polish && !net.controller.momentum);
    let polished = World::load(format!("{dir}/paper_circle.toml")).unwrap();
    let (a, b) = (run(&net, None).unwrap(), run(&polished, None).unwrap());
    assert!(a.collision_free && a.passed(), "{:?}", a.expectations);
    // dt/ε = 5000 steps per period at most: every period converged within it.
    let cap = (net.sim.dt / net.controller.epsilon).round() as usize;
    assert_eq!(a.not_converged_steps, 0);
    assert!(a.max_iterations <= cap, "{} > {cap}", a.max_iterations);
    assert!(a.p99_iterations <= a.max_iterations);
    assert!(
        a.mean_iterations > 5.0 * b.mean_iterations,
        "{} vs {}",
        a.mean_iterations,
        b.mean_iterations
    );
    // The same motion as the polished solver.
    assert!((a.max_tracking_error - b.max_tracking_error).abs() < 1e-7);
    assert!((a.min_clearance.overall - b.min_clearance.overall).abs() < 1e-7);
    // Too little network time per period shows up as unconverged periods.
    let short = World::load_with(
        format!("{dir}/paper_circle_network.toml"),
        &["controller.epsilon=2e-4".to_string()],
    )
    .unwrap();
    let c = run(&short, None).unwrap();
    assert!(
        c.not_converged_steps > 0,
        "25 steps per period should not always do"
    );
    assert!(c.max_iterations <= 50);
}
