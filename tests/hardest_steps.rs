//! The hardest steps: smooth activation against eq. (5)'s step at a 1 kHz servo rate,
//! the velocity damper's row, deliverable-rate bounds, the capped task feedback, and an
//! arm that returns to its task once the obstacles have gone.

mod common;

use clearance::control::{Controller, ControllerSpec, QpController, Sensed};
use clearance::robot::{JointLimits, Robot};
use clearance::run::{Summary, run};
use clearance::scheme::{
    Activation, CriticalPoint, JointRateBounds, Partner, Scheme, SchemeParams, StepInput, Tracking,
    build_qp,
};
use clearance::trajectory::Goal;
use clearance::world::World;
use common::world;
use nalgebra::{Matrix3xX, Point3, Unit, Vector3};

fn summary(name: &str, sets: &[&str]) -> Summary {
    run(&world(name, sets), None).unwrap()
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

#[test]
fn at_1_khz_smooth_activation_tracks_where_the_step_form_saturates_the_motors() {
    let smooth = summary(
        "paper_circle",
        &["sim.dt=0.001", "controller.activation=smooth"],
    );
    assert!(smooth.collision_free, "{:?}", smooth.first_contact);
    assert!(
        smooth.max_tracking_error <= 1e-4,
        "{}",
        smooth.max_tracking_error
    );
    assert_eq!(smooth.hardest_steps.saturated_steps, 0);
    // The paper's form, in the same world: the finding is the contrast.
    let step = summary("paper_circle", &["sim.dt=0.001"]);
    assert!(step.collision_free);
    assert!(
        step.hardest_steps.saturated_steps > 100,
        "{:?}",
        step.hardest_steps
    );
    assert!(step.max_tracking_error > 3.0 * smooth.max_tracking_error.max(1e-4));
    let (a_smooth, a_step) = (
        max(&smooth.hardest_steps.max_joint_acceleration),
        max(&step.hardest_steps.max_joint_acceleration),
    );
    assert!(
        a_smooth * 5.0 < a_step,
        "smooth {a_smooth}, step {a_step} rad/s²"
    );
    assert!(smooth.hardest_steps.row_switches * 20 < step.hardest_steps.row_switches);
}

#[test]
fn every_moving_world_at_1_khz_is_clear_smooth_and_within_the_motors() {
    for name in ["crossing", "orbit", "thrown"] {
        let w = world(name, &["sim.dt=0.001"]);
        assert_eq!(w.controller.params.activation, Activation::Smooth, "{name}");
        let s = run(&w, None).unwrap();
        assert!(s.collision_free, "{name}: {:?}", s.first_contact);
        assert!(
            s.max_tracking_error <= 1e-4,
            "{name}: {}",
            s.max_tracking_error
        );
        assert_eq!(s.hardest_steps.saturated_steps, 0, "{name}");
        let per_obstacle = s.hardest_steps.row_switches_per_second / w.obstacles.len() as f64;
        assert!(
            per_obstacle <= 1.0,
            "{name}: {per_obstacle} switches/s per obstacle"
        );
    }
}

#[test]
fn the_arm_returns_to_its_task_once_the_cubes_have_gone() {
    let w = world("two_cubes", &[]);
    let margin = w.controller.params.safety_margin;
    let mut buf = Vec::new();
    let s = run(&w, Some(&mut buf)).unwrap();
    assert!(s.collision_free, "{:?}", s.first_contact);
    assert!(
        s.track_steps > 0,
        "the sweeper should push the hand off its task"
    );
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let clear: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].starts_with("clearance_"))
        .collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let near = |r: &Vec<&str>| clear.iter().any(|&i| r[i].parse::<f64>().unwrap() < margin);
    let last_near = rows.iter().rposition(near).expect("the cubes come near");
    let t_left: f64 = rows[last_near + 1][col("time")].parse().unwrap();
    let (time, err, status) = (col("time"), col("tracking_error"), col("status"));
    let back = rows[last_near + 1..]
        .iter()
        .find(|r| r[err].parse::<f64>().unwrap() < 1e-3)
        .map(|r| r[time].parse::<f64>().unwrap())
        .expect("tracking comes back under 1 mm");
    assert!(
        back - t_left <= 2.0,
        "back at {back} s, the cubes left at {t_left} s"
    );
    for r in &rows[last_near + 1..] {
        assert_eq!(r[status], "solved", "unsolved at t = {}", r[time]);
    }
    assert!(s.final_tracking_error < 1e-3, "{}", s.final_tracking_error);
    let none = summary("two_cubes", &["controller.scheme=none"]);
    assert!(!none.collision_free, "the cubes must need avoiding");
}

/// A critical point with a hand-made Jacobian: link 3, normal +x, at clearance `d`.
fn point(d: f64, v_o: Vector3<f64>) -> CriticalPoint {
    let mut jc = Matrix3xX::zeros(3);
    jc[(0, 0)] = 0.5;
    jc[(0, 1)] = -0.2;
    jc[(1, 1)] = 0.3;
    jc[(2, 2)] = 0.4;
    CriticalPoint {
        link: 3,
        shape: 0,
        partner: Partner::Obstacle(0),
        partner_shape: 0,
        link_point: Point3::new(d + 0.05, 0.0, 0.0),
        obstacle_point: Point3::origin(),
        normal: Unit::new_normalize(Vector3::x()),
        distance: d,
        radius: 0.05,
        jacobian: jc,
        obstacle_velocity: v_o,
    }
}

/// The single obstacle row (coefficients, lower bound) of `scheme` for `cp`.
fn obstacle_row(
    scheme: Scheme,
    cp: &CriticalPoint,
    params: &SchemeParams,
) -> Option<(Vec<f64>, f64)> {
    let je = nalgebra::DMatrix::identity(3, 3);
    let bounds = JointRateBounds {
        lower: vec![-1.0; 3],
        upper: vec![1.0; 3],
    };
    let points = [cp.clone()];
    let input = StepInput {
        je: &je,
        re_dot: nalgebra::DVector::zeros(3),
        points: &points,
        bounds: &bounds,
        tracking: Tracking::Off,
    };
    let qp = build_qp(scheme, &input, params).unwrap();
    (qp.f.nrows() == 4).then(|| ((0..3).map(|j| qp.f[(0, j)]).collect(), qp.lower[0]))
}

#[test]
fn smooth_activation_is_slack_at_the_margin_and_firm_at_the_stop_distance() {
    let params = SchemeParams {
        safety_margin: 0.05,
        activation: Activation::Smooth,
        damper_gain: 0.4,
        stop_distance: Some(0.01),
        ..SchemeParams::default()
    };
    let v_o = Vector3::new(0.1, 0.0, 0.0);
    // ρ = d + radius; the row is ρ nᵀJc ≥ −ρ ξ (d − d_s)/(d_m − d_s) + ρ nᵀvO.
    for (d, rate) in [
        (0.049, -0.4 * 0.039 / 0.04),
        (0.01, 0.0),
        (0.002, 0.4 * 0.008 / 0.04),
    ] {
        let rho = d + 0.05;
        let (row, lower) = obstacle_row(Scheme::Inequality, &point(d, v_o), &params).unwrap();
        let want = [rho * 0.5, rho * -0.2, 0.0];
        for (a, b) in row.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "d {d}: row {row:?}");
        }
        let lo = rho * rate + rho * 0.1;
        assert!(
            (lower - lo).abs() < 1e-12,
            "d {d}: lower {lower}, want {lo}"
        );
    }
    // The step form has c at full strength right inside the margin.
    let step = SchemeParams {
        activation: Activation::Step,
        ..params
    };
    let (_, lower) = obstacle_row(Scheme::Inequality, &point(0.049, v_o), &step).unwrap();
    assert!((lower - (step.c + 0.099 * 0.1)).abs() < 1e-12);
    assert!(obstacle_row(Scheme::Inequality, &point(0.05, v_o), &params).is_none());
}

#[test]
fn the_damper_row_is_the_rate_of_the_clearance_with_or_without_obstacle_velocity() {
    let params = SchemeParams {
        safety_margin: 0.03,
        influence_distance: Some(0.3),
        stop_distance: Some(0.05),
        damper_gain: 1.0,
        ..SchemeParams::default()
    };
    let v_o = Vector3::new(-0.2, 0.3, 0.0);
    // d = 0.1 lies beyond the safety margin but within the influence distance.
    let (row, lower) = obstacle_row(Scheme::Damper, &point(0.1, v_o), &params).unwrap();
    assert_eq!(row, vec![0.5, -0.2, 0.0]);
    let xi = params.damper_gain;
    let want = -xi * (0.1 - 0.05) / (0.3 - 0.05) + (-0.2);
    assert!((lower - want).abs() < 1e-12, "{lower} vs {want}");
    assert!(obstacle_row(Scheme::Inequality, &point(0.1, v_o), &params).is_none());
    let mink = SchemeParams {
        obstacle_velocity: false,
        ..params
    };
    let (_, lower) = obstacle_row(Scheme::Damper, &point(0.1, v_o), &mink).unwrap();
    assert!((lower - (-0.2)).abs() < 1e-12, "{lower}");
    assert!(obstacle_row(Scheme::Damper, &point(0.3, v_o), &params).is_none());
}

#[test]
fn deliverable_bounds_brake_before_the_limits_and_stay_within_reach_of_the_last_command() {
    let l = JointLimits {
        lower: -1.0,
        upper: 1.0,
        velocity: 2.0,
        effort: 10.0,
    };
    let limits = [l; 3];
    let dt = 0.01;
    // Joint 0 mid-range, at rest: the window ±a·dt = ±0.1.
    // Joint 1 0.02 rad below its upper limit moving up at 0.5: braking by 0.1 rad/s per
    // step, bound −0.05 + √(0.05² + 2·10·0.02) ≈ 0.5844, one-step bound 2.0, window
    // [0.4, 0.6]: [0.4, 0.5844].
    // Joint 2 at 1.9 rad/s and 0.001 rad from the limit: it can only brake at most.
    let b = JointRateBounds::deliverable(
        &limits,
        &[0.0, 0.98, 0.999],
        dt,
        &[0.0, 0.5, 1.9],
        &[10.0, 10.0, 10.0],
    );
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(b.lower[0], -0.1) && close(b.upper[0], 0.1), "{b:?}");
    let brake = -0.05 + (0.05f64.powi(2) + 0.4).sqrt();
    assert!(close(b.lower[1], 0.4) && close(b.upper[1], brake), "{b:?}");
    assert!(close(b.lower[2], 1.8) && close(b.upper[2], 1.8), "{b:?}");
}

#[test]
fn acceleration_bounds_keep_every_command_step_within_reach() {
    let a = [3.0, 3.0, 5.0, 5.0, 20.0, 20.0, 20.0];
    let set = format!("controller.max_joint_acceleration={a:?}");
    for name in ["crossing", "paper_circle"] {
        let s = summary(name, &["sim.dt=0.001", &set]);
        for (k, (got, lim)) in s
            .hardest_steps
            .max_joint_acceleration
            .iter()
            .zip(a)
            .enumerate()
        {
            assert!(
                *got <= lim * (1.0 + 1e-9),
                "{name} joint {k}: {got} > {lim} rad/s²"
            );
        }
        assert!(s.collision_free, "{name}: {:?}", s.first_contact);
    }
}

#[test]
fn the_joint_space_inertia_of_a_pendulum_is_m_l_squared_plus_its_own_moment() {
    let urdf = r#"<robot name="p">
      <link name="a"/>
      <link name="b"><inertial><origin xyz="0 0 0.4"/><mass value="2"/>
        <inertia ixx="0.03" iyy="0.04" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
        <limit lower="-3" upper="3" velocity="1" effort="8"/></joint>
    </robot>"#;
    let r = Robot::from_urdf_str(urdf, "pendulum.urdf", None, None).unwrap();
    for q in [0.0, 0.7, -2.0] {
        let m = r.mass_matrix(&[q]);
        assert!((m[(0, 0)] - (2.0 * 0.16 + 0.04)).abs() < 1e-12, "{m}");
    }
    let a = r.deliverable_acceleration(&[0.0]);
    assert!((a[0] - 0.5 * 8.0 / 0.36).abs() < 1e-12, "{a:?}");
    // The PA10: symmetric, positive definite, and "auto" gives finite positive bounds.
    let pa10 = world("paper_circle", &[]);
    let m = pa10.robot.mass_matrix(&pa10.initial_joints);
    assert!((&m - m.transpose()).abs().max() < 1e-12);
    assert!(m.clone().cholesky().is_some(), "{m}");
    let w = world("crossing", &["controller.max_joint_acceleration=\"auto\""]);
    let auto = w.controller.max_joint_acceleration.unwrap();
    assert_eq!(auto.len(), 7);
    assert!(auto.iter().all(|a| a.is_finite() && *a > 0.0), "{auto:?}");
}

#[test]
fn the_task_feedback_is_capped_so_a_far_target_asks_for_a_reachable_speed() {
    let w = world("paper_circle", &["sim.engine=kinematic"]);
    let mut spec = ControllerSpec::for_robot(&w.robot);
    spec.scheme = Scheme::None;
    spec.feedback_gain = 50.0;
    spec.max_task_speed = 0.05;
    let mut c = QpController::new(&spec, &w.robot, 0.005);
    let q = w.initial_joints.clone();
    let frames = w.robot.forward(&q);
    let tool = Point3::from(frames.links[w.robot.tip()].translation.vector);
    let m = Sensed {
        time: 0.0,
        joint_positions: q.clone(),
        joint_rates: vec![0.0; 7],
        link_poses: frames.links.clone(),
        obstacle_poses: vec![],
        range: 0.0,
        pairs: vec![],
        self_pairs: vec![],
    };
    // 0.3 m off: K·0.3 = 15 m/s uncapped; the tool may be asked for 0.05 m/s.
    let target = tool + Vector3::new(0.0, 0.3, 0.0);
    let cmd = c.command(&m, &Goal::position(target, Vector3::zeros()));
    let je = frames.point_jacobian(w.robot.tip(), &tool);
    let v = je * nalgebra::DVector::from_vec(cmd.rates.clone());
    assert!((v.norm() - 0.05).abs() < 1e-6, "tool speed {}", v.norm());
    assert!(
        (v.normalize() - Vector3::y()).norm() < 1e-6,
        "direction {v:?}"
    );
}

#[test]
fn an_unreachable_task_falls_back_to_best_effort_tracking_toward_it() {
    // 3 m in 1 s is beyond the joint-rate limits: the exact QP is infeasible, the best
    // effort still moves the tool toward the target.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml");
    let text = std::fs::read_to_string(path).unwrap().replace(
        "type = \"circle\"\nradius = 0.2\ntilt_x = 0.5235987755982988\nduration = 10.0",
        "type = \"line\"\nto = [3.0, 0.0, 1.0]\nduration = 1.0",
    );
    let sets = vec![
        "sim.duration=0.5".to_string(),
        "sim.engine=kinematic".to_string(),
    ];
    let w = World::from_str_with(&text, std::path::Path::new(path), &sets).unwrap();
    let start = w.robot.end_effector(&w.initial_joints);
    let mut runner = clearance::run::Runner::new(&w);
    let mut track = 0;
    while !runner.finished() {
        let r = runner.step();
        track += usize::from(r.command.safe_action == clearance::SafeAction::Track);
    }
    let end = runner.truth().exact.tool_position(&w.robot);
    assert!(track > 50, "{track} best-effort steps");
    assert!(
        end.x - start.x > 0.05,
        "the tool moved {} m toward x = 3",
        end.x - start.x
    );
}

#[test]
fn the_damper_scheme_runs_everywhere_a_scheme_does() {
    for name in ["crossing", "orbit", "thrown", "two_cubes"] {
        let s = summary(name, &["controller.scheme=damper"]);
        assert_eq!(s.scheme, clearance::Scheme::Damper);
        assert!(s.collision_free, "{name}: {:?}", s.first_contact);
    }
    // Its row counts come out in the metrics, and the kinematic twin never saturates.
    let k = summary(
        "crossing",
        &["controller.scheme=damper", "sim.engine=kinematic"],
    );
    assert_eq!(k.hardest_steps.saturated_steps, 0);
    assert_eq!(k.hardest_steps.rate_error_rms, 0.0);
    assert!(k.hardest_steps.row_switches > 0);
}

#[test]
fn with_auto_acceleration_bounds_the_paper_world_at_1_khz_never_locks() {
    // The paper's start has O2 8.1 mm from the upper arm, inside the smooth rows' stop
    // distance (10 mm): the row asks for an escape the first 1 ms window cannot deliver
    // from rest. The relaxed QP moves toward it at the motors' pace; before it, every
    // one of the 10 000 steps held (400 mm off the circle).
    for engine in ["rapier", "kinematic"] {
        let s = summary(
            "paper_circle",
            &[
                "sim.dt=0.001",
                "controller.activation=smooth",
                "controller.max_joint_acceleration=\"auto\"",
                &format!("sim.engine={engine}"),
            ],
        );
        assert!(s.collision_free, "{engine}: {:?}", s.first_contact);
        assert!(
            s.max_tracking_error <= 1e-4,
            "{engine}: {}",
            s.max_tracking_error
        );
        assert_eq!(s.hold_steps, 0, "{engine}");
        assert!(
            s.relax_steps >= 1,
            "{engine}: the start needs the relaxed QP"
        );
        assert!(
            s.relax_steps + s.track_steps + s.avoid_steps <= 10,
            "{engine}: {} steps off the main QP",
            s.relax_steps + s.track_steps + s.avoid_steps
        );
    }
}

#[test]
fn every_bundled_world_passes_its_expectations_with_auto_acceleration_bounds() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "toml").then(|| p.file_stem().unwrap().to_string_lossy().into())
        })
        .collect();
    names.sort();
    for name in &names {
        for engine in ["rapier", "kinematic"] {
            let s = summary(
                name,
                &[
                    "controller.max_joint_acceleration=\"auto\"",
                    &format!("sim.engine={engine}"),
                ],
            );
            assert!(s.passed(), "{name} on {engine}: {:?}", s.expectations);
            assert!(
                s.collision_free,
                "{name} on {engine}: {:?}",
                s.first_contact
            );
        }
    }
}

#[test]
fn a_joint_driven_to_its_limit_stops_within_a_dt_squared_over_8_of_it() {
    // The PA10 leaning out at S1 = 3.0 rad (limit 3.0892) is told to carry its tool
    // 0.4 rad further round the base in 2 s: S1 runs into its limit under acceleration
    // bounds (a = 2 rad/s² at S1). In the twin the joint never passes the limit by more
    // than a·dt²/8 (the discrete braking bound's promise), plus rounding.
    let (a, dt) = (2.0, 0.005);
    let w = world(
        "paper_circle",
        &[
            "robot.initial_joints=[3.0, 0.6, 0.0, 0.8, 0.0, 0.5, 0.0]",
            "task={ type = \"line\", to = [-0.767, -0.203, 0.747], duration = 2.0 }",
            "sim.duration=3.0",
            "controller.max_joint_acceleration=[2.0, 2.0, 4.0, 4.0, 20.0, 20.0, 20.0]",
            "sim.engine=kinematic",
            "obstacle=[]",
            "expect={}",
        ],
    );
    let upper = w.robot.limits()[0].upper;
    let mut runner = clearance::Runner::new(&w);
    let mut closest: f64 = f64::NEG_INFINITY;
    while !runner.finished() {
        runner.step();
        closest = closest.max(runner.truth().exact.joint_positions[0] - upper);
    }
    assert!(
        closest <= a * dt * dt / 8.0 + 1e-9,
        "S1 past its limit by {closest}"
    );
    assert!(
        closest > -1e-3,
        "S1 reaches its limit ({closest} rad short)"
    );
}

#[test]
fn the_damper_rate_constant_is_capped_at_one_over_the_period() {
    // d_a = 0.02, d_s = 0.004, ξ = 0.5: k = 0.5/0.016 = 31.25 1/s. Held for h = 0.05 s
    // that is kh = 1.5625: the clearance would step from d to d_s − 0.5625(d − d_s).
    // Capped at 1/h = 20: at d = 0.012 the row allows closing at 20·0.008 = 0.16 m/s,
    // exactly what reaches d_s in one step (0.012 − 0.05·0.16 = 0.004).
    let mut p = SchemeParams {
        safety_margin: 0.02,
        damper_gain: 0.5,
        ..SchemeParams::default()
    };
    assert!((p.damper_rate(Scheme::Inequality, 0.012) + 31.25 * 0.008).abs() < 1e-12);
    p.period = Some(0.05);
    let rate = p.damper_rate(Scheme::Inequality, 0.012);
    assert!((rate + 0.16).abs() < 1e-12, "{rate}");
    assert!((0.012 + 0.05 * rate - 0.004).abs() < 1e-12);
    // a short period leaves k alone
    p.period = Some(0.005);
    assert!((p.damper_rate(Scheme::Inequality, 0.012) + 31.25 * 0.008).abs() < 1e-12);
}

#[test]
fn at_a_coarse_step_a_fast_ball_is_still_held_off_the_forearm() {
    // crossing at safety_margin 0.02 (d_s 4 mm) and dt 0.05 s, the ball at 0.4 m/s
    // (20 mm per step): with the continuous-time rate constant (kh = 1.56) this ball
    // touched E2_link in the twin; capped at 1/dt it is held at the stop distance.
    let s = summary(
        "crossing",
        &[
            "sim.engine=kinematic",
            "controller.safety_margin=0.02",
            "sim.dt=0.05",
            "obstacle.0.motion.velocity=[0.0, 0.4, 0.0]",
        ],
    );
    assert!(s.collision_free, "{:?}", s.first_contact);
    assert!(
        s.min_clearance.overall > 0.003,
        "{}",
        s.min_clearance.overall
    );
}
