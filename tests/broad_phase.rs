//! The broad-phase distance measurement against brute force: on seeded random scenes
//! (PA10 capsules and cylinders, Panda mesh hulls; 1–200 obstacles of every shape kind
//! at random poses), every pair within the range and every obstacle's clearance equal
//! what the exact query ([`proximity`]) gives on every link-shape/obstacle pair.

mod common;

use clearance::control::{FAR, Sensed};
use clearance::physics::{
    Body, Obstacle, ObstacleShape, SceneShapes, Truth, clearances, measure_pairs, proximity,
};
use clearance::world::World;
use common::world;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_shape(rng: &mut ChaCha8Rng) -> ObstacleShape {
    match rng.random_range(0..4) {
        0 => ObstacleShape::Ball {
            radius: rng.random_range(0.01..0.15),
        },
        1 => ObstacleShape::Cuboid {
            half_extents: Vector3::new(
                rng.random_range(0.01..0.2),
                rng.random_range(0.01..0.2),
                rng.random_range(0.01..0.2),
            ),
        },
        2 => ObstacleShape::Capsule {
            half_height: rng.random_range(0.01..0.3),
            radius: rng.random_range(0.01..0.1),
        },
        _ => ObstacleShape::Point,
    }
}

/// One seeded scene: a random configuration of `w`'s arm, `count` obstacles within
/// 1.5 m of its base at random orientations, a random range; measured by the crate and
/// by brute force.
fn check_scene(w: &World, seed: u64, count: usize, stats: &mut [usize; 2]) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let robot = &w.robot;
    let q: Vec<f64> = robot
        .limits()
        .iter()
        .map(|l| rng.random_range(l.lower.max(-3.0)..l.upper.min(3.0)))
        .collect();
    let links = robot.forward(&q).links;
    let obstacles: Vec<Obstacle> = (0..count)
        .map(|k| Obstacle {
            name: format!("o{k}"),
            shape: random_shape(&mut rng),
            position: Point3::new(
                rng.random_range(-1.5..1.5),
                rng.random_range(-1.5..1.5),
                rng.random_range(-0.5..1.8),
            ),
            body: Body::Fixed,
            orientation: clearance::UnitQuaternion::identity(),
        })
        .collect();
    let poses: Vec<Isometry3<f64>> = obstacles
        .iter()
        .map(|o| {
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let rot = UnitQuaternion::from_scaled_axis(axis * 3.0);
            Isometry3::from_parts(Translation3::from(o.position.coords), rot)
        })
        .collect();
    let range = rng.random_range(0.01..0.4);
    let shapes = SceneShapes::new(robot, &obstacles);
    let pairs = measure_pairs(&shapes, &links, &poses, range, |_, _| Vector3::zeros());
    let m = Sensed {
        time: 0.0,
        joint_positions: q.clone(),
        joint_rates: vec![0.0; q.len()],
        link_poses: links.clone(),
        obstacle_poses: poses.clone(),
        range,
        pairs,
        self_pairs: vec![],
    };
    let m = Truth {
        exact: m,
        touches: vec![],
        self_touches: vec![],
    };
    let clear = clearances(&shapes, &m);
    let tag = format!(
        "{} seed {seed}, {count} obstacles, range {range:.3}",
        w.name
    );
    for (j, (op, ob)) in poses.iter().zip(&shapes.obstacles).enumerate() {
        let mut min = FAR;
        for (li, lp) in links.iter().enumerate() {
            // Brute force: every shape of the link, the exact query on each; each
            // shape is its own pair.
            for (si, s) in shapes.links[li].iter().enumerate() {
                let pair = proximity(&(lp * s.local), &s.shape, op, &ob.shape, FAR)
                    .map_or(f64::INFINITY, |c| c.distance);
                min = min.min(pair);
                let got = m
                    .exact
                    .pairs
                    .iter()
                    .find(|p| p.link == li && p.shape == si && p.obstacle == j);
                stats[0] += usize::from(pair.is_finite());
                stats[1] += usize::from(got.is_some());
                if pair < range {
                    let got = got
                        .unwrap_or_else(|| panic!("{tag}: pair {li}.{si}/{j} at {pair} missing"));
                    assert!(
                        (got.proximity.distance - pair).abs() <= 1e-12,
                        "{tag}: pair {li}.{si}/{j}: {} vs {pair}",
                        got.proximity.distance
                    );
                } else if let Some(got) = got {
                    // Reported beyond the range: still exact.
                    assert!(
                        (got.proximity.distance - pair).abs() <= 1e-12,
                        "{tag}: pair {li}.{si}/{j} beyond range: {} vs {pair}",
                        got.proximity.distance
                    );
                }
            }
        }
        assert!(
            (clear[j] - min).abs() <= 1e-12,
            "{tag}: clearance of obstacle {j} ({:?}): {} vs {min}",
            obstacles[j].shape,
            clear[j]
        );
    }
}

#[test]
fn broad_phase_pairs_and_clearances_equal_brute_force_on_random_scenes() {
    let mut stats = [0usize; 2];
    for name in ["paper_circle", "panda_crossing"] {
        let w = world(name, &[]);
        let mut rng = ChaCha8Rng::seed_from_u64(16);
        for seed in 0..40 {
            let count = match seed {
                0 => 1,
                1 => 200,
                _ => rng.random_range(1..=200),
            };
            check_scene(&w, seed, count, &mut stats);
        }
    }
    // The scenes must leave most pairs out of range, or the broad phase went untested.
    assert!(
        stats[1] * 4 < stats[0],
        "{} of {} pairs measured",
        stats[1],
        stats[0]
    );
}

#[test]
fn a_run_reports_the_exact_clearance_of_obstacles_beyond_the_range() {
    // The paper world plus a box and a ball far outside the measuring range: the
    // step records (trace, playback) and the summary must carry their exact clearance.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml");
    let mut text = std::fs::read_to_string(path).unwrap();
    text.push_str(
        "[[obstacle]]\nname = \"far_box\"\nshape = { type = \"cuboid\", half_extents = [0.1, 0.2, 0.3] }\nposition = [1.6, -0.4, 0.5]\nbody = \"fixed\"\n\
         [[obstacle]]\nname = \"far_ball\"\nshape = { type = \"ball\", radius = 0.05 }\nposition = [-1.2, 1.1, 1.4]\nbody = \"fixed\"\n",
    );
    let w = World::from_str_with(&text, std::path::Path::new(path), &[]).unwrap();
    let range = w.controller.params.measuring_range();
    let n = w.obstacles.len();
    let mut runner = clearance::run::Runner::new(&w);
    let mut lowest = [FAR; 2];
    for _ in 0..100 {
        let r = runner.step();
        let m = &runner.truth().exact;
        let shapes = runner.engine().shapes();
        for (k, j) in [n - 2, n - 1].into_iter().enumerate() {
            let (op, ob) = (&m.obstacle_poses[j], &shapes.obstacles[j]);
            let mut min = FAR;
            for (lp, link) in m.link_poses.iter().zip(&shapes.links) {
                for s in link {
                    let c = proximity(&(lp * s.local), &s.shape, op, &ob.shape, FAR).unwrap();
                    min = min.min(c.distance);
                }
            }
            assert!(min > range && min < FAR, "obstacle {j} at {min}");
            assert!(
                m.pairs.iter().all(|p| p.obstacle != j),
                "a far pair was measured"
            );
            assert!(
                (r.clearance[j] - min).abs() <= 1e-12,
                "t {}: obstacle {j}: {} vs {min}",
                r.time,
                r.clearance[j]
            );
            lowest[k] = lowest[k].min(min);
        }
    }
    let s = runner.finish();
    for (k, name) in ["far_box", "far_ball"].into_iter().enumerate() {
        let got = s.min_clearance.per_obstacle[name];
        assert!(
            (got - lowest[k]).abs() <= 1e-12,
            "{name}: {got} vs {}",
            lowest[k]
        );
    }
}
