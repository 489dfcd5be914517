//! The two engines on the paper world (10 s simulated at dt 5 ms), and the network proper
//! (`paper_circle_network`, Rapier): one whole run per iteration, no trace. Real-time
//! factor = 10 s / the reported time.

/// The command line's allocator (`src/main.rs`), so these figures are the CLI's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clearance::run::run;
use clearance::world::World;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml");
    let mut g = c.benchmark_group("paper_world_run");
    g.sample_size(10);
    let network = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/paper_circle_network.toml"
    );
    for (name, file, engine) in [
        ("rapier", path, "rapier"),
        ("kinematic", path, "kinematic"),
        ("network_proper_rapier", network, "rapier"),
    ] {
        let w =
            World::load_with(file, &[format!("sim.engine={engine}")]).expect("bundled world loads");
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| black_box(run(&w, None).expect("runs without a trace")))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
