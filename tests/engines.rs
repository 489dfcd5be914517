//! The two engines behind one seam: the kinematic twin against figures computed here
//! (forward kinematics of θ0 + t·θ̇, the integral of the min-norm rates, the ballistic
//! formula), and the two engines side by side where they agree and where they differ.

mod common;

use clearance::physics::{Engine, EngineKind, KinematicEngine, RapierEngine};
use clearance::run::{Runner, Summary, run};
use clearance::world::World;
use common::world;
use nalgebra::{DVector, Matrix3, Vector3};
use std::path::Path;

/// The paper world's arm and task with the given extra TOML (obstacles) appended.
fn paper_with(extra: &str, sets: &[&str]) -> World {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml");
    let base = std::fs::read_to_string(path).unwrap();
    let cut = base.find("[[obstacle]]").unwrap();
    let expect = base.find("[expect]").unwrap();
    let text = format!("{}{extra}\n{}", &base[..cut], &base[expect..]);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::from_str_with(&text, Path::new(path), &sets).unwrap()
}

#[test]
fn a_constant_rate_command_moves_every_link_as_forward_kinematics_says() {
    let w = world("paper_circle", &[]);
    let mut e = KinematicEngine::new(&w.robot, &w.initial_joints, &w.obstacles, &w.sim);
    let rates = [0.1, -0.2, 0.3, 0.15, -0.25, 0.4, 0.5];
    e.set_joint_rate_targets(&rates);
    let dt = w.sim.dt;
    for k in 1..=400 {
        e.advance();
        let t = k as f64 * dt;
        let q: Vec<f64> = w
            .initial_joints
            .iter()
            .zip(&rates)
            .map(|(q0, r)| q0 + t * r)
            .collect();
        let expected = w.robot.forward(&q);
        let m = e.measure(0.05).exact;
        assert!((m.time - t).abs() < 1e-12, "time {} at step {k}", m.time);
        assert_eq!(m.joint_rates, rates.to_vec());
        for (i, (got, want)) in m.link_poses.iter().zip(&expected.links).enumerate() {
            let d = (got.translation.vector - want.translation.vector).norm();
            let a = got.rotation.angle_to(&want.rotation);
            assert!(
                d < 1e-12 && a < 1e-12,
                "link {i} at step {k}: {d:e} m, {a:e} rad"
            );
        }
    }
}

#[test]
fn without_obstacles_and_feedback_the_joints_integrate_the_min_norm_rates() {
    // K = 0, no obstacle: every step's QP is min ½‖θ̇‖² s.t. Je θ̇ = ṙd, whose answer
    // (bounds inactive on this slow circle) is θ̇ = Jeᵀ(Je Jeᵀ)⁻¹ ṙd. Integrate that here.
    let w = paper_with("", &["controller.feedback_gain=0", "sim.engine=kinematic"]);
    assert!(w.obstacles.is_empty());
    let mut runner = Runner::new(&w);
    let tip = w.robot.tip();
    let mut q = DVector::from_vec(w.initial_joints.clone());
    let r0 = w.robot.forward(q.as_slice()).links[tip].translation.vector;
    let r0 = nalgebra::Point3::from(r0);
    let dt = w.sim.dt;
    let mut worst: f64 = 0.0;
    let mut k = 0;
    while !runner.finished() {
        let t = k as f64 * dt;
        let f = w.robot.forward(q.as_slice());
        let je = f.point_jacobian(tip, &f.link_origin(tip));
        let (_, rd_dot) = w.task.desired(&r0, t);
        let jjt: Matrix3<f64> = &je * je.transpose();
        let rate = je.transpose() * jjt.try_inverse().unwrap() * rd_dot;
        q += rate * dt;
        let rec = runner.step();
        let m = &runner.truth().exact;
        for (a, b) in m.joint_positions.iter().zip(q.iter()) {
            worst = worst.max((a - b).abs());
        }
        let tool = w.robot.forward(q.as_slice()).links[tip].translation.vector;
        assert!(
            (rec.actual.coords - tool).norm() < 1e-7,
            "step {k}: tool {:?} vs {:?}",
            rec.actual,
            tool
        );
        k += 1;
    }
    assert_eq!(k, 2000);
    assert!(
        worst < 1e-7,
        "joint positions differ by up to {worst:e} rad"
    );
}

#[test]
fn a_free_flying_obstacle_follows_the_ballistic_formula() {
    let extra = r#"
[[obstacle]]
name = "stone"
shape = { type = "ball", radius = 0.02 }
position = [1.5, -1.0, 2.0]
body = "dynamic"
mass = 0.2
velocity = [0.3, 0.8, 1.5]
"#;
    let w = paper_with(extra, &["sim.gravity=[0.5, 0.0, -9.81]"]);
    let mut e = KinematicEngine::new(&w.robot, &w.initial_joints, &w.obstacles, &w.sim);
    let (p0, v0, g) = (
        Vector3::new(1.5, -1.0, 2.0),
        Vector3::new(0.3, 0.8, 1.5),
        Vector3::new(0.5, 0.0, -9.81),
    );
    for k in 1..=300 {
        e.advance();
        let t = k as f64 * w.sim.dt;
        let m = e.measure(0.05).exact;
        let want = p0 + v0 * t + g * (0.5 * t * t);
        let got = m.obstacle_poses[0].translation.vector;
        assert!((got - want).norm() < 1e-9, "t {t}: {got:?} vs {want:?}");
    }
}

#[test]
fn both_engines_see_the_same_critical_points_at_the_start() {
    for name in ["paper_circle", "crossing", "orbit", "thrown"] {
        let w = world(name, &[]);
        let margin = 1.0; // wide, so that every pair near the arm is compared
        let a = RapierEngine::new(&w.robot, &w.initial_joints, &w.obstacles, &w.sim)
            .measure(margin)
            .exact;
        let b = KinematicEngine::new(&w.robot, &w.initial_joints, &w.obstacles, &w.sim)
            .measure(margin)
            .exact;
        assert_eq!(a.pairs.len(), b.pairs.len(), "{name}");
        assert!(!a.pairs.is_empty(), "{name}: no pairs measured");
        for (p, q) in a.pairs.iter().zip(&b.pairs) {
            assert_eq!((p.link, p.obstacle), (q.link, q.obstacle), "{name}");
            let d = (p.proximity.distance - q.proximity.distance).abs();
            let c = (p.proximity.point1 - q.proximity.point1).norm();
            let o = (p.proximity.point2 - q.proximity.point2).norm();
            let v = (p.obstacle_velocity - q.obstacle_velocity).norm();
            assert!(
                d < 1e-9 && c < 1e-9 && o < 1e-9 && v < 1e-9,
                "{name}: {p:?} vs {q:?}"
            );
        }
    }
}

/// A run's trace columns whose names start with `prefix`, and the `critical_points`
/// column, per step.
fn columns(w: &World, prefix: &str) -> (Summary, Vec<Vec<f64>>, Vec<usize>) {
    let mut buf = Vec::new();
    let s = run(w, Some(&mut buf)).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let cols: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].starts_with(prefix))
        .collect();
    let active = header.iter().position(|h| *h == "critical_points").unwrap();
    let (mut rows, mut counts) = (Vec::new(), Vec::new());
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        rows.push(cols.iter().map(|&i| cells[i].parse().unwrap()).collect());
        counts.push(cells[active].parse().unwrap());
    }
    (s, rows, counts)
}

#[test]
fn on_the_paper_world_at_5_ms_the_engines_agree() {
    let (r, rc, ra) = columns(&world("paper_circle", &[]), "clearance_");
    let (k, kc, ka) = columns(
        &world("paper_circle", &["sim.engine=kinematic"]),
        "clearance_",
    );
    assert_eq!((r.engine.name(), k.engine.name()), ("rapier", "kinematic"));
    assert!(r.collision_free && k.collision_free);
    assert_eq!(rc.len(), 2001, "t = 0 and 2000 steps");
    assert_eq!(rc.len(), kc.len());
    // Step by step while both runs have had the same rows active (the scheme's own
    // switching near the margin later amplifies the motors' tiny rate errors).
    let same = ra.iter().zip(&ka).take_while(|(a, b)| a == b).count();
    assert!(same > 1400, "active rows first differ at step {same}");
    for (k, (a, b)) in rc.iter().zip(&kc).take(same).enumerate() {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-4, "step {k}: clearance {x} vs {y}");
        }
    }
    // The closest approach to each obstacle over the whole run.
    for (o, d) in &r.min_clearance.per_obstacle {
        let e = k.min_clearance.per_obstacle[o];
        assert!((d - e).abs() < 1e-4, "{o}: {d} vs {e}");
    }
    // And both collide without avoidance, on the same pair at nearly the same moment.
    let r = run(&world("paper_circle", &["controller.scheme=none"]), None).unwrap();
    let k = run(
        &world(
            "paper_circle",
            &["controller.scheme=none", "sim.engine=kinematic"],
        ),
        None,
    )
    .unwrap();
    let (rc, kc) = (r.first_contact.unwrap(), k.first_contact.unwrap());
    assert_eq!(
        (rc.link.as_str(), rc.obstacle.as_str()),
        (kc.link.as_str(), kc.obstacle.as_str())
    );
    assert!((rc.time - kc.time).abs() < 0.05, "{rc:?} vs {kc:?}");
}

#[test]
fn at_1_ms_tracking_is_a_physics_effect() {
    // The ideal motors follow eq. (5)'s rate jumps; Rapier's torque-limited ones cannot.
    let sets = ["sim.dt=0.001"];
    let r = run(&world("paper_circle", &sets), None).unwrap();
    let k = run(
        &world("paper_circle", &["sim.dt=0.001", "sim.engine=kinematic"]),
        None,
    )
    .unwrap();
    assert!(r.collision_free && k.collision_free);
    assert!(
        k.max_tracking_error < 1e-5,
        "kinematic {}",
        k.max_tracking_error
    );
    assert!(
        r.max_tracking_error > 1e-4,
        "rapier {}",
        r.max_tracking_error
    );
}

#[test]
fn every_moving_world_is_touched_without_avoidance_in_both_engines() {
    for engine in EngineKind::built() {
        for name in ["crossing", "orbit", "thrown"] {
            let set = format!("sim.engine={engine}");
            let s = run(&world(name, &["controller.scheme=none", &set]), None).unwrap();
            assert!(
                !s.collision_free,
                "{name} on {engine}: no contact without avoidance"
            );
            let s = run(&world(name, &[&set]), None).unwrap();
            assert!(
                s.collision_free,
                "{name} on {engine}: {:?}",
                s.first_contact
            );
        }
    }
}

#[test]
fn an_unknown_engine_is_refused_with_the_choices() {
    let e = World::load_with(
        format!("{}/worlds/crossing.toml", env!("CARGO_MANIFEST_DIR")),
        &["sim.engine=bullet".to_string()],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("unknown engine 'bullet'; expected one of: rapier, kinematic"),
        "{e}"
    );
}
