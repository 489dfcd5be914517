//! Arms from MJCF (feature `mujoco`): the chain read from MuJoCo's compiled model against
//! MuJoCo's own kinematics and mass matrix of the same file, the bundled UR5e world on
//! every engine, and the errors of a wrong description. Without the feature: refused.

#[cfg(not(feature = "mujoco"))]
#[test]
fn a_build_without_the_feature_refuses_an_mjcf_robot_and_says_how_to_get_it() {
    let e = clearance::World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/mjcf/ur5e_crossing.toml"
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("needs MuJoCo's compiler"), "{e}");
    assert!(e.contains("--features mujoco"), "{e}");
}

#[cfg(feature = "mujoco")]
mod with_mujoco {
    use clearance::robot::{MjcfOptions, Robot};
    use clearance::{World, run};
    use mujoco_rs::prelude::*;
    use mujoco_rs::wrappers::mj_model::MjtObjBase;
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};
    use rand::{Rng, SeedableRng};

    const UR5E: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/ur5e/ur5e.xml");

    fn ur5e() -> Robot {
        Robot::from_mjcf_file(UR5E, &MjcfOptions::default()).unwrap()
    }

    #[test]
    fn the_chain_stands_where_mujoco_puts_the_bodies_at_random_poses() {
        let robot = ur5e();
        assert_eq!(robot.dof(), 6);
        let m = MjModel::from_xml(UR5E).unwrap();
        let mut d = MjData::new(&m);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let q: Vec<f64> = (0..6).map(|_| rng.random_range(-3.0..3.0)).collect();
            d.qpos_mut().copy_from_slice(&q);
            d.kinematics();
            let f = robot.forward(&q);
            for (i, link) in robot.links.iter().enumerate().skip(1) {
                let b = m.name_to_id(MjtObjBase::mjOBJ_BODY, &link.name).unwrap();
                let (p, r) = (d.xpos()[b], d.xquat()[b]);
                let ours = f.links[i];
                let dp = (ours.translation.vector - Vector3::new(p[0], p[1], p[2])).norm();
                let theirs =
                    UnitQuaternion::from_quaternion(Quaternion::new(r[0], r[1], r[2], r[3]));
                let angle = (ours.rotation.inverse() * theirs).angle();
                assert!(
                    dp < 1e-12 && angle < 1e-9,
                    "{}: {dp} m, {angle} rad",
                    link.name
                );
            }
        }
    }

    #[test]
    fn the_mass_matrix_is_mujocos_without_its_armature() {
        let robot = ur5e();
        let m = MjModel::from_xml(UR5E).unwrap();
        let mut d = MjData::new(&m);
        let q = [0.3, -1.2, 1.0, -0.7, 0.4, 0.2];
        d.qpos_mut().copy_from_slice(&q);
        d.forward();
        let mut full = vec![0.0; 36];
        d.full_m(&mut full).unwrap();
        let ours = robot.mass_matrix(&q);
        let armature = m.dof_armature();
        for i in 0..6 {
            for j in 0..6 {
                let theirs = full[i * 6 + j] - if i == j { armature[i] } else { 0.0 };
                assert!(
                    (ours[(i, j)] - theirs).abs() < 1e-9,
                    "M[{i},{j}]: {} vs {theirs}",
                    ours[(i, j)]
                );
            }
        }
    }

    fn crossing(sets: &[&str]) -> World {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        World::load_with(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/worlds/mjcf/ur5e_crossing.toml"
            ),
            &sets,
        )
        .unwrap()
    }

    #[test]
    fn the_ur5e_world_is_avoided_with_avoidance_and_touched_without_on_every_engine() {
        for engine in ["rapier", "mujoco", "kinematic"] {
            let e = format!("sim.engine={engine}");
            let s = run(&crossing(&[&e]), None).unwrap();
            assert!(s.collision_free, "{engine}: {:?}", s.first_contact);
            assert!(s.min_clearance.overall > 0.005, "{engine}");
            let s = run(&crossing(&[&e, "controller.scheme=none"]), None).unwrap();
            let c = s.first_contact.expect("the ball reaches the forearm");
            assert_eq!(c.link, "forearm_link", "{engine}");
        }
    }

    #[test]
    fn a_wrong_robot_description_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let world = |robot: &str| {
            let p = dir.path().join("w.toml");
            let text = std::fs::read_to_string(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/worlds/mjcf/ur5e_crossing.toml"
            ))
            .unwrap();
            let start = text.find("[robot]").unwrap();
            let end = text.find("[task]").unwrap();
            std::fs::write(&p, format!("{}{robot}\n{}", &text[..start], &text[end..])).unwrap();
            World::load(&p).unwrap_err().to_string()
        };
        let root = env!("CARGO_MANIFEST_DIR");
        let q = "initial_joints = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]";
        let e = world(&format!(
            "[robot]\nmjcf = \"{root}/urdf/pa10.urdf\"\n{q}\nvelocity_limits = [1.0]"
        ));
        assert!(e.contains("a URDF: give it as [robot] urdf"), "{e}");
        let e = world(&format!(
            "[robot]\nmjcf = \"{root}/robots/ur5e/ur5e.xml\"\n{q}"
        ));
        assert!(e.contains("an MJCF gives no joint velocity limits"), "{e}");
        let e = world(&format!(
            "[robot]\nmjcf = \"{root}/robots/ur5e/ur5e.xml\"\n{q}\nvelocity_limits = [1.0, 1.0]"
        ));
        assert!(e.contains("velocity_limits has 2 values"), "{e}");
        let e = world(&format!(
            "[robot]\nurdf = \"{root}/urdf/pa10.urdf\"\nmjcf = \"{root}/robots/ur5e/ur5e.xml\"\n{q}"
        ));
        assert!(e.contains("both urdf and mjcf"), "{e}");
        let e = world(&format!(
            "[robot]\nmjcf = \"{root}/robots/ur5e/ur5e.xml\"\n{q}\nvelocity_limits = [1, 1, 1, 1, 1, 1]\ntip_link = \"hand\""
        ));
        assert!(e.contains("hand") && e.contains("wrist_3_link"), "{e}");
    }
}
