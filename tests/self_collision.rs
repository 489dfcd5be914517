//! Self-collision: the arm's own link pairs measured against brute force, the relative
//! Jacobian of a self critical point against finite differences of the forward
//! kinematics, and the bundled world whose task drives the Panda's hand into its own base
//! column — touched without the rows, avoided with them, in both engines.

use clearance::physics::{SceneShapes, measure_self};
use clearance::run::{Runner, Summary};
use clearance::scheme::Partner;
use clearance::world::World;
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::query;

fn world(sets: &[&str]) -> World {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/panda_self.toml"),
        &sets,
    )
    .unwrap()
}

fn run(w: &World) -> Summary {
    let mut r = Runner::new(w);
    while !r.finished() {
        r.step();
    }
    r.finish()
}

fn pose(p: &Isometry3<f64>) -> Pose {
    let q = p.rotation.quaternion();
    Pose::from_parts(
        Vector::new(p.translation.x, p.translation.y, p.translation.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

#[test]
fn the_hand_driven_into_the_base_touches_it_without_rows_and_not_with_them() {
    for engine in ["rapier", "kinematic"] {
        let with = run(&world(&[&format!("sim.engine=\"{engine}\"")]));
        assert!(with.passed(), "{engine}: {:?}", with.expectations);
        assert!(with.self_collision_free && with.first_self_contact.is_none());
        let d = with.min_self_clearance.unwrap();
        assert!(d > 0.0 && d < 0.05, "{engine}: the rows acted: {d}");
        // The task asks for a point inside the base column: it cannot be met.
        assert!(with.max_tracking_error > 0.02, "{engine}");
        let without = run(&world(&[
            &format!("sim.engine=\"{engine}\""),
            "controller.self_collision=false",
        ]));
        assert!(
            !without.self_collision_free && !without.passed(),
            "{engine}"
        );
        let c = without.first_self_contact.clone().unwrap();
        assert_eq!(
            (c.link.as_str(), c.other.as_str()),
            ("panda_link1", "panda_hand")
        );
        assert!(without.self_contact_steps > 100, "{engine}");
        // Self-contacts are counted apart from obstacle contacts.
        assert!(
            without.collision_free && without.contact_steps == 0,
            "{engine}"
        );
        // The hand followed the task into the column.
        assert!(without.max_tracking_error < 1e-3, "{engine}");
    }
}

#[test]
fn every_scheme_keeps_the_hand_off_the_base() {
    for scheme in ["inequality", "sign", "damper", "equality"] {
        let s = run(&world(&[&format!("controller.scheme=\"{scheme}\"")]));
        assert!(
            s.self_collision_free,
            "{scheme}: {:?}",
            s.first_self_contact
        );
        assert!(s.min_self_clearance.unwrap() > 0.0, "{scheme}");
    }
    let none = run(&world(&["controller.scheme=\"none\""]));
    assert!(!none.self_collision_free, "no scheme, no rows");
}

#[test]
fn self_distances_equal_brute_force_on_random_poses() {
    let w = world(&[]);
    let robot = &w.robot;
    let shapes = SceneShapes::new(robot, &[]);
    let pairs = &shapes.self_pairs;
    // No pair joined by a single joint: each link's neighbours are never checked.
    for &(a, b) in pairs {
        assert!(b > a + 1, "{a}-{b} share a joint");
    }
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let range = 0.06;
    for _ in 0..200 {
        let q: Vec<f64> = robot
            .limits()
            .iter()
            .map(|l| rng.random_range(l.lower..l.upper))
            .collect();
        let poses = robot.forward(&q).links;
        let got = measure_self(&shapes.links, &poses, pairs, range);
        let mut nearest = f64::INFINITY;
        for &(a, b) in pairs {
            // Each shape pair is its own entry.
            for (si, sa) in shapes.links[a].iter().enumerate() {
                for (oi, sb) in shapes.links[b].iter().enumerate() {
                    let pa = pose(&(poses[a] * sa.local));
                    let pb = pose(&(poses[b] * sb.local));
                    let d = query::contact(&pa, sa.shape.as_ref(), &pb, sb.shape.as_ref(), 100.0)
                        .unwrap()
                        .unwrap()
                        .dist;
                    nearest = nearest.min(d);
                    let m = got.iter().find(|p| {
                        p.link == a && p.shape == si && p.other == b && p.other_shape == oi
                    });
                    if d < range {
                        let m =
                            m.unwrap_or_else(|| panic!("{a}.{si}-{b}.{oi} at {d} m not measured"));
                        assert!((m.proximity.distance - d).abs() < 1e-9, "{a}.{si}-{b}.{oi}");
                    }
                }
            }
        }
        // Every measured pair is a candidate, and the closest is there when within range.
        for p in &got {
            assert!(pairs.contains(&(p.link, p.other)));
        }
        let min = got
            .iter()
            .map(|p| p.proximity.distance)
            .fold(f64::INFINITY, f64::min);
        if nearest < range {
            assert!(
                (min - nearest).abs() < 1e-9,
                "closest pair: {min} vs {nearest}"
            );
        }
    }
}

#[test]
fn a_self_critical_point_moves_with_the_relative_jacobian() {
    let w = world(&[]);
    let robot = &w.robot;
    let mut r = Runner::new(&w);
    let mut found = None;
    while !r.finished() && found.is_none() {
        let q = r.truth().exact.joint_positions.clone();
        let c = r.control();
        found = c
            .critical_points
            .iter()
            .find(|p| matches!(p.partner, Partner::Link(_)))
            .cloned()
            .map(|p| (q, p));
        r.apply(c);
    }
    let (q, cp) = found.expect("the rows act in this world");
    let Partner::Link(b) = cp.partner else {
        unreachable!()
    };
    let a = cp.link;
    let f = robot.forward(&q);
    let c_local = f.links[a].inverse() * cp.link_point;
    let o_local = f.links[b].inverse() * cp.obstacle_point;
    let h = 1e-6;
    for k in 0..q.len() {
        let at = |dq: f64| {
            let mut qq = q.clone();
            qq[k] += dq;
            let g = robot.forward(&qq);
            (g.links[a] * c_local) - (g.links[b] * o_local)
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        let col = cp.jacobian.column(k);
        assert!((fd - col).norm() < 1e-6, "joint {k}: {col:?} vs {fd:?}");
    }
}

#[test]
fn a_world_starting_in_self_contact_is_refused_naming_the_links() {
    let w = world(&[]);
    let shapes = SceneShapes::new(&w.robot, &[]);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let q = loop {
        let q: Vec<f64> = w
            .robot
            .limits()
            .iter()
            .map(|l| rng.random_range(l.lower..l.upper))
            .collect();
        let poses = w.robot.forward(&q).links;
        if measure_self(&shapes.links, &poses, &shapes.self_pairs, 0.0)
            .iter()
            .any(|p| p.proximity.distance < -0.01)
        {
            break q;
        }
    };
    let list = q
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let sets = vec![format!("robot.initial_joints=[{list}]")];
    let e = World::load_with(
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/panda_self.toml"),
        &sets,
    )
    .expect_err("starts in self-contact")
    .to_string();
    assert!(e.contains("initial joints put link 'panda_"), "{e}");
    assert!(e.contains("does not touch itself"), "{e}");
}
