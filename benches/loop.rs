//! The control loop's cost: one control step (signed-distance queries + QP + solve, with
//! smooth activation and acceleration bounds) and one full simulated step (control +
//! Rapier step + judging on the bodies), on the paper's circle task among 2, 10, 50 and 200
//! moving balls, and the Franka Panda with its mesh hulls in `worlds/panda_crossing.toml`
//! (case `panda_meshes`). Time only: the accuracy of these runs is what the tests check.

/// The command line's allocator (`src/main.rs`), so these figures are the CLI's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clearance::run::Runner;
use clearance::world::World;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

/// The paper's arm and circle, with `count` balls (r 2–5 cm) oscillating on a shell
/// 0.45–0.9 m from the shoulder, seeded so every run times the same world.
fn world(count: usize) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(count as u64);
    let mut text = String::from(
        r#"name = "bench"
[robot]
urdf = "urdf/pa10.urdf"
base_link = "base_link"
tip_link = "tool"
initial_joints = [0.0, -0.7854, 0.0, 1.5708, 0.0, -0.7854, 0.0]
[task]
type = "circle"
radius = 0.2
tilt_x = 0.5236
duration = 10.0
[controller]
scheme = "inequality"
solver = "sdnn"
safety_margin = 0.05
feedback_gain = 50.0
activation = "smooth"
max_joint_acceleration = "auto"
[sim]
dt = 0.005
"#,
    );
    let mut placed = 0;
    while placed < count {
        let dir = nalgebra::Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(0.0..1.0),
        )
        .normalize();
        let c = nalgebra::Vector3::new(0.0, 0.0, 0.317) + dir * rng.random_range(0.45..0.9);
        let candidate = format!(
            "[[obstacle]]\nname = \"b{placed}\"\nshape = {{ type = \"ball\", radius = {:.3} }}\nposition = [{:.4}, {:.4}, {:.4}]\nbody = \"kinematic\"\nmotion = {{ type = \"sine\", amplitude = [{:.3}, {:.3}, 0.0], period = {:.2} }}\n",
            rng.random_range(0.02..0.05),
            c.x,
            c.y,
            c.z,
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
            rng.random_range(2.0..6.0),
        );
        let trial = format!("{text}{candidate}");
        // A ball drawn inside the arm is rejected by validation: draw again.
        if World::from_str_with(
            &trial,
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("bench.toml")
                .as_path(),
            &[],
        )
        .is_ok()
        {
            text = trial;
            placed += 1;
        }
    }
    World::from_str_with(
        &text,
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("bench.toml"),
        &[],
    )
    .expect("bench world is valid")
}

/// Times `part` of each step over `iters` consecutive steps of the world, restarting
/// it when its duration runs out.
fn time_steps(w: &World, iters: u64, control_only: bool) -> Duration {
    let margin = w.controller.params.safety_margin;
    let mut runner = Runner::new(w);
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        if runner.finished() {
            runner = Runner::new(w);
        }
        let t0 = Instant::now();
        if control_only {
            // The runner measured these pairs at the end of the last step; a control
            // step on its own does it first.
            black_box(runner.engine().measure(margin));
        }
        let cmd = runner.control();
        if control_only {
            total += t0.elapsed();
            black_box(runner.apply(cmd));
        } else {
            black_box(runner.apply(cmd));
            total += t0.elapsed();
        }
    }
    total
}

/// The Franka Panda with its mesh collision hulls (11 hulls on 9 links), in its bundled
/// world: one ball crossing above the forearm.
fn panda_world() -> World {
    World::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/panda_crossing.toml"))
        .expect("the bundled Panda world loads")
}

fn bench(c: &mut Criterion) {
    for (group, control_only) in [("control_step", true), ("sim_step", false)] {
        let mut g = c.benchmark_group(group);
        for count in [2, 10, 50, 200] {
            let w = world(count);
            g.bench_function(BenchmarkId::from_parameter(count), |b| {
                b.iter_custom(|iters| time_steps(&w, iters, control_only))
            });
        }
        let panda = panda_world();
        g.bench_function(BenchmarkId::from_parameter("panda_meshes"), |b| {
            b.iter_custom(|iters| time_steps(&panda, iters, control_only))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
