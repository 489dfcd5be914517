//! Each solver on the same fixed QP sets with 0, 2, 8 and 32 obstacle rows: cold (state
//! reset before every call, independent random problems) and warm (state kept, a
//! sequence of consecutive control-step QPs 1 ms apart). One call per bench iteration.
//! Before timing, each case prints its iterations (median, max) and its worst distance
//! to Clarabel's answer, so speed is compared at a known accuracy.

/// The command line's allocator (`src/main.rs`), so these figures are the CLI's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clearance::qp::Qp;
use clearance::robot::Robot;
use clearance::solver::samples;
use clearance::solver::{NetworkSettings, Solver, SolverKind, Status};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const ROWS: [usize; 4] = [0, 2, 8, 32];
/// Independent problems for cold starts.
const SET: usize = 200;
/// Consecutive control steps (1 s at 1 ms) for warm starts.
const SEQUENCE: usize = 1000;

fn pa10() -> Robot {
    Robot::from_urdf_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pa10.urdf"),
        None,
        None,
    )
    .expect("bundled URDF loads")
}

/// Solves the whole set once (as the bench will), returning iterations per call, the
/// worst |x − x_clarabel| over solved calls, and how many calls were not solved.
fn profile(
    solver: &mut dyn Solver,
    set: &[Qp],
    cold: bool,
    reference: &[nalgebra::DVector<f64>],
) -> (Vec<usize>, f64, usize) {
    solver.reset();
    let mut its = Vec::new();
    let mut worst = 0.0_f64;
    let mut unsolved = 0;
    for (qp, x) in set.iter().zip(reference) {
        if cold {
            solver.reset();
        }
        let s = solver.solve(qp);
        its.push(s.report.iterations);
        if s.report.status == Status::Solved {
            worst = worst.max((&s.x - x).amax());
        } else {
            unsolved += 1;
        }
    }
    its.sort_unstable();
    (its, worst, unsolved)
}

/// The solvers as configured by default, plus the SDNN without the polish step (the
/// Euler steps with momentum alone) to show what the polish buys.
fn variants() -> Vec<(&'static str, SolverKind, NetworkSettings)> {
    let plain = NetworkSettings {
        polish: false,
        ..NetworkSettings::default()
    };
    vec![
        ("sdnn", SolverKind::Sdnn, NetworkSettings::default()),
        ("sdnn_no_polish", SolverKind::Sdnn, plain),
        ("dnn", SolverKind::Dnn, NetworkSettings::default()),
        ("clarabel", SolverKind::Clarabel, NetworkSettings::default()),
    ]
}

fn bench(c: &mut Criterion) {
    let robot = pa10();
    for (mode, cold) in [("cold", true), ("warm", false)] {
        let mut group = c.benchmark_group(format!("solve_{mode}"));
        for rows in ROWS {
            let set = if cold {
                samples::random_set(&robot, 42 + rows as u64, rows, SET)
            } else {
                samples::sequence(&robot, 42 + rows as u64, rows, SEQUENCE, 1e-3)
            };
            let mut xs = Vec::new();
            for (name, kind, settings) in variants() {
                let mut solver = kind.build(settings);
                let mut profiled = false;
                let mut k = 0;
                group.bench_function(BenchmarkId::new(name, rows), |b| {
                    // Runs only for benches the filter selects, once.
                    if !profiled {
                        if xs.is_empty() {
                            let mut clarabel = SolverKind::Clarabel.build(NetworkSettings::default());
                            xs = set.iter().map(|qp| clarabel.solve(qp).x).collect();
                        }
                        let (its, worst, unsolved) = profile(solver.as_mut(), &set, cold, &xs);
                        eprintln!(
                            "solve_{mode}/{name}/{rows}: iterations median {} max {}, worst |x - x_clarabel| {worst:.1e}, unsolved {unsolved}/{}",
                            its[its.len() / 2],
                            its[its.len() - 1],
                            set.len()
                        );
                        solver.reset();
                        profiled = true;
                    }
                    b.iter(|| {
                        let qp = &set[k % set.len()];
                        k += 1;
                        if cold {
                            solver.reset();
                        }
                        black_box(solver.solve(black_box(qp)))
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
