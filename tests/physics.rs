//! Physics in the loop: the bundled worlds, the paper's experiment with and without
//! avoidance, the adapter's kinematics, and a world whose QP is infeasible by construction.

use clearance::control::FAR;
use clearance::physics::{Engine, RapierEngine, clearances, proximity};
use clearance::robot::Robot;
use clearance::run::run;
use clearance::world::World;

fn world(name: &str, sets: &[&str]) -> World {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(
        format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR")),
        &sets,
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Runs and returns the summary and the trace rows (header, rows).
fn run_traced(w: &World) -> (clearance::run::Summary, Vec<String>, Vec<Vec<String>>) {
    let mut buf = Vec::new();
    let s = run(w, Some(&mut buf)).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (s, header, rows)
}

#[test]
fn every_bundled_world_passes_its_own_expectations() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let w = World::load(&path).unwrap_or_else(|e| panic!("{e}"));
        if w.stress.is_some() {
            continue;
        }
        let s = run(&w, None).unwrap();
        assert!(s.passed(), "{}: {:?}", path.display(), s.expectations);
        count += 1;
    }
    assert!(
        count >= 4,
        "expected the paper world and three moving-obstacle worlds"
    );
}

#[test]
fn paper_world_tracks_avoids_and_keeps_o2_from_closing_in() {
    let w = world("paper_circle", &[]);
    let (s, header, rows) = run_traced(&w);
    assert!(s.collision_free, "{:?}", s.first_contact);
    assert!(
        s.max_tracking_error < 6e-4,
        "tracking {}",
        s.max_tracking_error
    );
    assert!(
        (s.duration - 10.0).abs() < 1e-9,
        "simulated {} s",
        s.duration
    );
    let col = header.iter().position(|h| h == "clearance_O2").unwrap();
    let d: Vec<f64> = rows.iter().map(|r| r[col].parse().unwrap()).collect();
    let margin = w.controller.params.safety_margin;
    let entry = d
        .iter()
        .position(|&v| v < margin)
        .expect("O2 comes inside the margin");
    // once inside the margin the distance does not shrink (eq. 5 with c > 0)
    let mut lowest = d[entry];
    for (k, &v) in d.iter().enumerate().skip(entry) {
        if v >= margin {
            break;
        }
        assert!(
            v >= lowest - 2e-5,
            "O2 clearance fell from {lowest} to {v} at step {k}"
        );
        lowest = lowest.max(v);
    }
}

#[test]
fn paper_world_without_avoidance_collides() {
    let w = world("paper_circle", &["controller.scheme=none"]);
    let s = run(&w, None).unwrap();
    assert!(!s.collision_free);
    let c = s.first_contact.clone().expect("a first contact");
    assert!(c.time > 0.0 && c.depth >= 0.0);
    assert!(!s.passed());
}

#[test]
fn moving_obstacle_worlds_need_avoidance() {
    // Each bundled moving-obstacle world is collision free with its scheme (checked
    // above) and is touched without one: the obstacle really crosses the arm's way.
    for name in [
        "crossing",
        "orbit",
        "thrown",
        "panda_crossing",
        "iiwa_crossing",
        "panda_hand",
        "neo_scene",
    ] {
        let s = run(&world(name, &["controller.scheme=none"]), None).unwrap();
        let c = s
            .first_contact
            .unwrap_or_else(|| panic!("{name}: no contact without avoidance"));
        assert!(c.depth > 0.0 || c.force > 0.0, "{name}: {c:?}");
    }
}

#[test]
fn simulated_link_poses_match_the_kinematic_model() {
    let w = world("paper_circle", &[]);
    let mut sim = RapierEngine::new(&w.robot, &w.initial_joints, &w.obstacles, &w.sim);
    let robot: &Robot = &w.robot;
    let margin = w.controller.params.safety_margin;
    for step in 0..200 {
        let m = sim.measure(margin).exact;
        let f = robot.forward(&m.joint_positions);
        for i in 0..robot.links.len() {
            let d = (m.link_poses[i].translation.vector - f.links[i].translation.vector).norm();
            assert!(
                d < 1e-9,
                "link {i} at step {step}: sim and FK differ by {d:e}"
            );
        }
        sim.set_joint_rate_targets(&[0.1, -0.1, 0.2, 0.1, -0.2, 0.3, 0.1]);
        sim.advance();
    }
    let rates = sim.measure(margin).exact.joint_rates;
    assert!(
        (rates[0] - 0.1).abs() < 1e-3 && (rates[5] - 0.3).abs() < 1e-3,
        "{rates:?}"
    );
}

#[test]
fn culled_measurement_equals_the_brute_force_one() {
    // 40 balls around the arm: pairs within the margin and each obstacle's clearance
    // (`clearances`, as the reports take it) must be exactly what querying every
    // link-shape/obstacle pair gives.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml");
    let base = std::fs::read_to_string(path).unwrap();
    let mut text = base.clone();
    for k in 0..40 {
        let a = k as f64 * 0.61;
        let r = 0.35 + 0.02 * (k % 9) as f64;
        text.push_str(&format!(
            "[[obstacle]]\nname = \"b{k}\"\nshape = {{ type = \"ball\", radius = 0.03 }}\nposition = [{:.4}, {:.4}, {:.4}]\nbody = \"fixed\"\n",
            r * a.cos(),
            r * a.sin(),
            0.3 + 0.02 * k as f64
        ));
    }
    let w = World::from_str_with(&text, std::path::Path::new(path), &[]).unwrap();
    let mut sim = RapierEngine::new(&w.robot, &w.initial_joints, &w.obstacles, &w.sim);
    let margin = w.controller.params.safety_margin;
    for step in 0..60 {
        let truth = sim.measure(margin);
        let clear = clearances(sim.shapes(), &truth);
        let m = &truth.exact;
        let pairs = &m.pairs;
        for (j, clear) in clear.iter().enumerate() {
            let (op, os) = (&m.obstacle_poses[j], &sim.shapes().obstacles[j].shape);
            let mut min = FAR;
            for li in 0..w.robot.links.len() {
                let pose = m.link_poses[li];
                let mut best = FAR;
                for s in &sim.shapes().links[li] {
                    if let Some(p) = proximity(&(pose * s.local), &s.shape, op, os, FAR) {
                        best = best.min(p.distance);
                    }
                }
                min = min.min(best);
                let got = pairs.iter().find(|p| p.link == li && p.obstacle == j);
                if best < margin {
                    let got = got.unwrap_or_else(|| panic!("step {step}: pair {li}/{j} missing"));
                    assert_eq!(got.proximity.distance, best);
                }
            }
            assert_eq!(*clear, min, "step {step}: clearance of obstacle {j}");
        }
        sim.set_joint_rate_targets(&[0.4, -0.3, 0.5, 0.4, -0.5, 0.6, 0.3]);
        sim.advance();
    }
}

#[test]
fn infeasible_world_reports_infeasible_steps_and_no_nan() {
    // the end effector is asked to move 3 m in 1 s: beyond the joint-rate limits
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml");
    let text = std::fs::read_to_string(path).unwrap().replace(
        "type = \"circle\"\nradius = 0.2\ntilt_x = 0.5235987755982988\nduration = 10.0",
        "type = \"line\"\nto = [3.0, 0.0, 1.0]\nduration = 1.0",
    );
    assert!(text.contains("type = \"line\""));
    let sets = vec!["sim.duration=0.5".to_string()];
    let w = World::from_str_with(&text, std::path::Path::new(path), &sets).unwrap();
    let (s, _, rows) = run_traced(&w);
    assert!(s.infeasible_steps > 0, "{s:?}");
    for r in &rows {
        for v in &r[..r.len() - 3] {
            if let Ok(x) = v.parse::<f64>() {
                assert!(x.is_finite(), "non-finite value in trace: {r:?}");
            }
        }
    }
}

#[test]
fn set_indexes_arrays_of_tables() {
    let w = world("crossing", &["obstacle.0.position=[-0.235, -0.5, 0.9]"]);
    assert_eq!(w.obstacles[0].position.z, 0.9);
    let e = World::load_with(
        format!("{}/worlds/crossing.toml", env!("CARGO_MANIFEST_DIR")),
        &["obstacle.3.body=fixed".to_string()],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("'3' is not an index of 'obstacle' (it has 1 entries"),
        "{e}"
    );
}
