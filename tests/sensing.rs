//! Sensing: the controller sees the measurement of `latency_steps` ago, with Gaussian
//! noise on distances, points and obstacle velocities drawn from a seed; the judge sees
//! the truth.

use clearance::control::Sensed;
use clearance::run::{Runner, Summary};
use clearance::world::World;

fn world(sets: &[&str]) -> World {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml"),
        &sets,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `w`, returning the truth after each step, what the controller saw before it, and
/// the summary.
fn run(w: &World) -> (Vec<Sensed>, Vec<Sensed>, Summary) {
    let mut r = Runner::new(w);
    let (mut truth, mut seen) = (vec![r.truth().exact.clone()], Vec::new());
    while !r.finished() {
        seen.push(r.sensed().clone());
        r.step();
        truth.push(r.truth().exact.clone());
    }
    (truth, seen, r.finish())
}

#[test]
fn latency_shifts_the_controllers_view_by_exactly_k_steps() {
    for engine in ["kinematic", "rapier"] {
        for k in [0usize, 1, 3] {
            let w = world(&[
                &format!("sim.engine=\"{engine}\""),
                &format!("sim.latency_steps={k}"),
                "sim.duration=1.0",
            ]);
            let (truth, seen, _) = run(&w);
            assert_eq!(seen.len(), 200);
            for (i, view) in seen.iter().enumerate() {
                // Before step i the present is truth[i]; the view is k steps older (the
                // first measurement until k steps have passed).
                let want = &truth[i.saturating_sub(k)];
                assert_eq!(view, want, "{engine} k = {k}, step {i}");
            }
            if k > 0 {
                assert_ne!(seen[50], truth[50], "{engine} k = {k}: the view is stale");
            }
        }
    }
}

#[test]
fn noise_is_gaussian_of_the_given_sigma_on_distances_and_velocities() {
    let w = world(&[
        "sim.engine=\"kinematic\"",
        "sim.distance_noise=0.002",
        "sim.velocity_noise=0.01",
        "controller.scheme=\"none\"",
    ]);
    let (truth, seen, _) = run(&w);
    let (mut dd, mut dp, mut dv) = (Vec::new(), Vec::new(), Vec::new());
    for (i, view) in seen.iter().enumerate() {
        let t = &truth[i];
        assert_eq!(
            view.joint_positions, t.joint_positions,
            "encoders are exact"
        );
        for (a, b) in view.pairs.iter().zip(&t.pairs) {
            assert_eq!((a.link, a.obstacle), (b.link, b.obstacle));
            dd.push(a.proximity.distance - b.proximity.distance);
            dp.extend((a.proximity.point2 - b.proximity.point2).iter().copied());
            dv.extend((a.obstacle_velocity - b.obstacle_velocity).iter().copied());
        }
    }
    let stats = |x: &[f64]| {
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        (mean, sd, x.len())
    };
    for (name, x, sigma) in [
        ("distance", &dd, 0.002),
        ("point", &dp, 0.002),
        ("velocity", &dv, 0.01),
    ] {
        let (mean, sd, n) = stats(x);
        assert!(n >= 1000, "{name}: {n} samples");
        // With n ≥ 1000 samples the sample σ is within 10 % and the mean within 4 σ/√n.
        assert!((sd / sigma - 1.0).abs() < 0.1, "{name}: σ {sd} vs {sigma}");
        assert!(
            mean.abs() < 4.0 * sigma / (n as f64).sqrt(),
            "{name}: mean {mean}"
        );
    }
}

#[test]
fn noise_is_reproducible_by_seed_and_differs_across_seeds() {
    let noisy = |seed: u64| {
        let w = world(&[
            "sim.distance_noise=0.005",
            &format!("sim.noise_seed={seed}"),
        ]);
        let (truth, seen, s) = run(&w);
        (truth, seen, s.min_clearance.overall, s.max_tracking_error)
    };
    let (t1, v1, c1, e1) = noisy(1);
    let (t2, v2, c2, e2) = noisy(1);
    assert_eq!(v1, v2, "same seed, same view");
    assert_eq!(t1, t2, "same seed, same run");
    assert_eq!((c1, e1), (c2, e2));
    let (t3, v3, _, _) = noisy(2);
    assert_ne!(v1, v3, "another seed, another view");
    assert_ne!(t1.last(), t3.last(), "and another run");
    // The judge sees the truth: without noise the view is the truth itself.
    let (t0, v0, _) = run(&world(&[]));
    assert!(v0.iter().zip(&t0).all(|(a, b)| a == b));
}

#[test]
fn sensing_keys_out_of_range_are_errors_naming_the_key() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml");
    for (set, want) in [
        ("sim.latency_steps=-1", "latency_steps = -1"),
        ("sim.latency_steps=5000", "from 0 to 1000"),
        (
            "sim.distance_noise=-0.001",
            "distance_noise [m] must be a finite number ≥ 0",
        ),
        ("sim.velocity_noise=-1.0", "velocity_noise [m/s] must be"),
        ("sim.noise_seed=-3", "noise_seed = -3"),
    ] {
        let e = World::load_with(path, &[set.to_string()])
            .expect_err(set)
            .to_string();
        assert!(e.contains(want), "{set}: {e}");
    }
}
