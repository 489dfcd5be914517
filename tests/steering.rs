//! A caller steering the run between steps: a kinematic obstacle moved and given a new
//! velocity (`Runner::steer_obstacle`), the goal replaced (`Runner::set_goal`), on both
//! engines; what the next measurement and the judge see, and what is refused.

use clearance::physics::SteerError;
use clearance::{Runner, World};
use nalgebra::{Point3, Vector3};

fn crossing(engine: &str) -> World {
    World::load_with(
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml"),
        &[format!("sim.engine={engine}"), "sim.duration=0.5".into()],
    )
    .unwrap()
}

#[test]
fn a_steered_obstacle_is_measured_where_it_was_put_and_moves_on_at_its_new_velocity() {
    for engine in ["kinematic", "rapier"] {
        let w = crossing(engine);
        let mut r = Runner::new(&w);
        for _ in 0..10 {
            r.step();
        }
        let dt = w.sim.dt;
        let (p, v) = (Point3::new(0.3, 0.4, 1.2), Vector3::new(0.0, 0.0, -0.2));
        r.steer_obstacle(0, p, v).unwrap();
        r.step();
        let seen = r.truth().exact.obstacle_poses[0].translation.vector;
        let expected = p.coords + v * dt;
        assert!(
            (seen - expected).norm() < 1e-9,
            "{engine}: {seen:?} vs {expected:?}"
        );
        for _ in 0..9 {
            r.step();
        }
        let seen = r.truth().exact.obstacle_poses[0].translation.vector;
        let expected = p.coords + v * (10.0 * dt);
        assert!(
            (seen - expected).norm() < 1e-9,
            "{engine}: {seen:?} vs {expected:?}"
        );
        let s = r.finish();
        assert!(s.steered, "{engine}");
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(json["steered"], true);
    }
}

#[test]
fn a_run_nobody_steered_does_not_write_steered() {
    let w = crossing("kinematic");
    let s = clearance::run(&w, None).unwrap();
    assert!(!s.steered);
    assert!(serde_json::to_value(&s).unwrap().get("steered").is_none());
}

#[test]
fn a_steered_ball_that_stays_away_leaves_the_arm_collision_free_where_the_world_file_collides() {
    // Without avoidance the crossing ball pushes into the forearm; steered away at
    // the start it never comes near.
    let mut w = crossing("kinematic");
    w.controller.scheme = clearance::Scheme::None;
    w.sim.duration = 10.0;
    assert!(!clearance::run(&w, None).unwrap().collision_free);
    let mut r = Runner::new(&w);
    r.steer_obstacle(0, Point3::new(2.0, 2.0, 2.0), Vector3::zeros())
        .unwrap();
    let mut closest = f64::INFINITY;
    while !r.finished() {
        closest = r.step().clearance.iter().copied().fold(closest, f64::min);
    }
    let s = r.finish();
    assert!(s.collision_free && s.steered);
    // From the first step on, the ball is far (the summary's minimum starts at t = 0,
    // before the steering).
    assert!(closest > 1.0, "{closest}");
}

#[test]
fn a_set_goal_is_tracked_and_judged() {
    let w = crossing("kinematic");
    let mut r = Runner::new(&w);
    let mut g = r.goal_now();
    let start = g.position;
    g.position = start + Vector3::new(0.0, 0.0, 0.01);
    g.velocity = Vector3::new(0.0, 0.02, 0.0);
    r.set_goal(g).unwrap();
    let t0 = r.truth().exact.time;
    let mut last = None;
    while !r.finished() {
        last = Some(r.step());
    }
    let rec = last.unwrap();
    let expected = g.position + g.velocity * (rec.time - t0);
    // The judge's desired position is the caller's goal, and the arm followed it.
    assert!((rec.desired - expected).norm() < 1e-12);
    assert!(rec.tracking_error < 1e-3, "{}", rec.tracking_error);
    assert!((rec.actual - start).norm() > 0.01);
    assert!(r.finish().steered);
    let mut r = Runner::new(&w);
    let mut bad = r.goal_now();
    bad.velocity.x = f64::NAN;
    assert_eq!(r.set_goal(bad), Err(clearance::run::GoalError::NonFinite));
    assert!(!r.finish().steered);
}

#[test]
fn steering_a_missing_fixed_or_dynamic_obstacle_is_refused() {
    let w = crossing("kinematic");
    let mut r = Runner::new(&w);
    let p = Point3::origin();
    assert_eq!(
        r.steer_obstacle(3, p, Vector3::zeros()),
        Err(SteerError::NoSuch { index: 3, count: 1 })
    );
    assert!(matches!(
        r.steer_obstacle(0, Point3::new(f64::NAN, 0.0, 0.0), Vector3::zeros()),
        Err(SteerError::NonFinite { .. })
    ));
    for (body, word) in [
        (clearance::Body::Fixed, "fixed"),
        (
            clearance::Body::Dynamic {
                mass: 1.0,
                velocity: Vector3::zeros(),
            },
            "dynamic",
        ),
    ] {
        for engine in ["kinematic", "rapier"] {
            let mut w = crossing(engine);
            w.obstacles[0].body = body.clone();
            let mut r = Runner::new(&w);
            let e = r.steer_obstacle(0, p, Vector3::zeros()).unwrap_err();
            assert!(e.to_string().contains(&format!("is a {word} body")), "{e}");
            assert!(!r.finish().steered);
        }
    }
}
