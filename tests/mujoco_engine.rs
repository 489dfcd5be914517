//! The MuJoCo engine (feature `mujoco`) against Rapier and the twin: every bundled world
//! to the same verdict, the paper world at dt 5 and 1 ms, contacts with forces, the
//! servo's tracking and its effort limit, free-flying and steered obstacles. Without the
//! feature: `engine = "mujoco"` refused with a message saying how to get it.

use clearance::{EngineKind, World};

fn load(path: &str, sets: &[&str]) -> Result<World, Box<clearance::WorldError>> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")), &sets).map_err(Box::new)
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn a_build_without_the_feature_refuses_mujoco_and_says_how_to_get_it() {
    let e = load("worlds/crossing.toml", &["sim.engine=mujoco"]).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("no MuJoCo engine"), "{msg}");
    assert!(msg.contains("--features mujoco"), "{msg}");
    assert!(msg.contains("scripts/mujoco-setup.sh"), "{msg}");
    assert!(!EngineKind::Mujoco.available());
    assert_eq!(
        EngineKind::built(),
        vec![EngineKind::Rapier, EngineKind::Kinematic]
    );
}

#[cfg(feature = "mujoco")]
mod with_mujoco {
    use super::*;
    use clearance::{Runner, run};
    use nalgebra::{Point3, Vector3};

    fn bundled() -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds"))
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                (p.extension()? == "toml")
                    .then(|| format!("worlds/{}", p.file_name().unwrap().to_string_lossy()))
            })
            .collect();
        v.sort();
        v
    }

    #[test]
    fn every_bundled_world_gets_rapiers_verdict_on_mujoco() {
        let worlds = bundled();
        assert!(worlds.len() >= 14, "{worlds:?}");
        for path in &worlds {
            for scheme in [None, Some("controller.scheme=none")] {
                let mut sets = vec![];
                if let Some(s) = scheme {
                    sets.push(s);
                }
                let r = run(
                    &load(path, &[&sets[..], &["sim.engine=rapier"]].concat()).unwrap(),
                    None,
                )
                .unwrap();
                let m = run(
                    &load(path, &[&sets[..], &["sim.engine=mujoco"]].concat()).unwrap(),
                    None,
                )
                .unwrap();
                assert_eq!(m.engine, EngineKind::Mujoco);
                assert_eq!(
                    r.collision_free, m.collision_free,
                    "{path} {scheme:?}: rapier {:?}, mujoco {:?}",
                    r.first_contact, m.first_contact
                );
                assert_eq!(
                    r.first_contact.as_ref().map(|c| &c.link),
                    m.first_contact.as_ref().map(|c| &c.link),
                    "{path} {scheme:?}"
                );
                assert_eq!(
                    r.self_collision_free, m.self_collision_free,
                    "{path} {scheme:?}"
                );
            }
        }
    }

    #[test]
    fn the_paper_world_is_collision_free_and_tracked_on_mujoco_at_5_and_1_ms() {
        for (dt, tracking) in [("sim.dt=0.005", 1e-4), ("sim.dt=0.001", 1e-3)] {
            let s = run(
                &load("worlds/paper_circle.toml", &["sim.engine=mujoco", dt]).unwrap(),
                None,
            )
            .unwrap();
            assert!(s.collision_free, "{dt}: {:?}", s.first_contact);
            assert!(s.task.kept, "{dt}");
            // At 1 ms the same rate changes ask 5× the torque of a 5 ms step: the efforts
            // bite on MuJoCo as on Rapier (518 and 576 saturated steps), 0.19 and 0.37 mm.
            assert!(
                s.max_tracking_error < tracking,
                "{dt}: {}",
                s.max_tracking_error
            );
            // O2 comes to 8.1 mm, as on Rapier and the twin.
            let m = s.min_clearance.overall;
            assert!((0.0075..0.0087).contains(&m), "{dt}: {m}");
        }
    }

    #[test]
    fn a_ball_pushed_into_the_held_arm_is_a_contact_with_force_and_moves_it() {
        let w = load(
            "worlds/crossing.toml",
            &["sim.engine=mujoco", "controller.scheme=none"],
        )
        .unwrap();
        let s = run(&w, None).unwrap();
        let c = s.first_contact.expect("the ball reaches the forearm");
        assert_eq!(
            (c.link.as_str(), c.obstacle.as_str()),
            ("E2_link", "crosser")
        );
        assert!(c.force > 0.0, "MuJoCo's contact carried force: {}", c.force);
        // The kinematic ball pushes the arm off its hold (the twin's arm never moves).
        assert!(s.max_tracking_error > 0.01, "{}", s.max_tracking_error);
    }

    #[test]
    fn the_servo_follows_its_command_until_the_effort_limit() {
        let w = load(
            "worlds/crossing.toml",
            &["sim.engine=mujoco", "sim.duration=0.5"],
        )
        .unwrap();
        let mut r = Runner::new(&w);
        let n = w.robot.dof();
        let rates: Vec<f64> = (0..n).map(|k| 0.1 * (k as f64 + 1.0) / n as f64).collect();
        for _ in 0..20 {
            r.step_with(rates.clone()).unwrap();
        }
        let v = &r.truth().exact.joint_rates;
        for k in 0..n {
            assert!(
                (v[k] - rates[k]).abs() < 1e-9,
                "joint {k}: {} vs {}",
                v[k],
                rates[k]
            );
        }
        // A rate no effort can reach in one step: the motor saturates, the rate lags.
        let mut fast = rates.clone();
        fast[1] = 100.0;
        let rec = r.step_with(fast).unwrap();
        assert!(rec.metrics.saturated, "{:?}", rec.metrics);
        assert!(r.truth().exact.joint_rates[1] < 50.0);
    }

    #[test]
    fn mujocos_bodies_stand_where_the_chains_kinematics_put_them() {
        // MuJoCo's own kinematics of the generated model against the robot's forward
        // kinematics, at start poses of all three arms (quaternion order, frames,
        // joint axes): a step with zero command from rest moves the arm by gravity only
        // as much as the servo lets it (nothing), so the poses are the start's.
        for path in [
            "worlds/crossing.toml",
            "worlds/panda_crossing.toml",
            "worlds/iiwa_crossing.toml",
        ] {
            let w = load(path, &["sim.engine=mujoco"]).unwrap();
            let r = Runner::new(&w);
            let seen = &r.truth().exact.link_poses;
            let expected = w.robot.forward(&w.initial_joints).links;
            for (i, (a, b)) in seen.iter().zip(&expected).enumerate() {
                let d = (a.translation.vector - b.translation.vector).norm();
                let angle = (a.rotation.inverse() * b.rotation).angle();
                assert!(
                    d < 1e-9 && angle < 1e-9,
                    "{path} link {i}: {d} m, {angle} rad"
                );
            }
        }
    }

    #[test]
    fn a_turned_box_keeps_its_orientation_on_mujoco() {
        let w = load(
            "worlds/crossing.toml",
            &[
                "sim.engine=mujoco",
                "sim.duration=0.1",
                r#"obstacle.0.shape={ type = "cuboid", half_extents = [0.05, 0.02, 0.01] }"#,
                "obstacle.0.orientation=[0.3, -0.2, 1.1]",
            ],
        )
        .unwrap();
        let k = load(
            "worlds/crossing.toml",
            &[
                "sim.engine=kinematic",
                "sim.duration=0.1",
                r#"obstacle.0.shape={ type = "cuboid", half_extents = [0.05, 0.02, 0.01] }"#,
                "obstacle.0.orientation=[0.3, -0.2, 1.1]",
            ],
        )
        .unwrap();
        let (mut a, mut b) = (Runner::new(&w), Runner::new(&k));
        for _ in 0..10 {
            a.step();
            b.step();
        }
        let (pa, pb) = (
            a.truth().exact.obstacle_poses[0],
            b.truth().exact.obstacle_poses[0],
        );
        assert!((pa.translation.vector - pb.translation.vector).norm() < 1e-9);
        assert!((pa.rotation.inverse() * pb.rotation).angle() < 1e-9);
        // And the pairs the controller is given are the same.
        let (da, db) = (&a.truth().exact.pairs, &b.truth().exact.pairs);
        assert_eq!(da.len(), db.len());
        for (x, y) in da.iter().zip(db) {
            assert!((x.proximity.distance - y.proximity.distance).abs() < 1e-6);
        }
    }

    #[test]
    fn a_thrown_ball_flies_ballistically_and_a_steered_one_goes_where_it_is_put() {
        let w = load(
            "worlds/thrown.toml",
            &["sim.engine=mujoco", "controller.scheme=none"],
        )
        .unwrap();
        let k = load(
            "worlds/thrown.toml",
            &["sim.engine=kinematic", "controller.scheme=none"],
        )
        .unwrap();
        let (mut a, mut b) = (Runner::new(&w), Runner::new(&k));
        for _ in 0..20 {
            a.step();
            b.step();
        }
        // Before any contact, MuJoCo's free flight is the twin's parabola (semi-implicit
        // Euler against the exact one: within g·dt·t).
        let (pa, pb) = (
            a.truth().exact.obstacle_poses[0].translation.vector,
            b.truth().exact.obstacle_poses[0].translation.vector,
        );
        assert!(
            (pa - pb).norm() < 9.81 * w.sim.dt * 0.1 + 1e-9,
            "{pa:?} vs {pb:?}"
        );
        let w = load("worlds/crossing.toml", &["sim.engine=mujoco"]).unwrap();
        let mut r = Runner::new(&w);
        let (p, v) = (Point3::new(0.3, 0.4, 1.2), Vector3::new(0.0, 0.0, -0.2));
        r.steer_obstacle(0, p, v).unwrap();
        r.step();
        let seen = r.truth().exact.obstacle_poses[0].translation.vector;
        assert!((seen - (p.coords + v * w.sim.dt)).norm() < 1e-9, "{seen:?}");
    }
}
