//! Stress-run throughput: 8 seeds of `stress_moving` (5 s simulated each) per iteration,
//! on 1 job and on all cores (runs per second = 8 / the reported time); and drawing the
//! 8 scenarios alone.

/// The command line's allocator (`src/main.rs`), so these figures are the CLI's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clearance::stress;
use clearance::world::World;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/stress_moving.toml"
    ))
    .expect("bundled world loads");
    let first = w.stress.as_ref().expect("a [stress] table").seed;
    let seeds: Vec<u64> = (first..first + 8).collect();
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let dir = tempfile::tempdir().expect("a temporary directory");
    let mut g = c.benchmark_group("stress_8_runs");
    g.sample_size(10);
    for jobs in [1, all] {
        g.bench_function(BenchmarkId::new("jobs", jobs), |b| {
            b.iter(|| {
                let out = dir.path().join(format!("runs_{jobs}.jsonl"));
                let _ = std::fs::remove_file(&out);
                stress::sweep(
                    &seeds,
                    jobs,
                    &out,
                    &|s| stress::run_seed(&w, s),
                    &|_, _, _| {},
                )
                .expect("sweep writes")
            })
        });
    }
    g.finish();
    let spec = w.stress.clone().expect("a [stress] table");
    let mut g = c.benchmark_group("stress_generate");
    g.sample_size(20);
    g.bench_function("8_scenarios", |b| {
        b.iter(|| {
            for &s in &seeds {
                std::hint::black_box(stress::scenario(&w, &spec, s).expect("draws"));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
