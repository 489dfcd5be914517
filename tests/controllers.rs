//! Controllers of a user's own, written here against the library's `Controller` trait:
//! they run through `Runner` in the same loop as the built-in QP controller, receive only
//! the sensed snapshot, and are judged on the simulated bodies the same way.

mod common;

use clearance::control::{Controller, RateCommand, Sensed};
use clearance::robot::Robot;
use clearance::run::{Runner, TRACE, Trace, run_into};
use clearance::{Goal, Status};
use common::world;
use nalgebra::{DMatrix, DVector};

/// Holds every joint still, whatever happens.
struct Hold;

impl Controller for Hold {
    fn command(&mut self, sensed: &Sensed, _: &Goal) -> RateCommand {
        RateCommand::rates(vec![0.0; sensed.joint_rates.len()])
    }

    fn name(&self) -> &str {
        "hold"
    }
}

/// Resolved-rate tracking, no avoidance: θ̇ = J⁺ (ṙd + K (rd − re)), on the tool's
/// sensed joint positions, through the library's own kinematics.
struct PseudoInverse {
    robot: Robot,
    gain: f64,
}

impl Controller for PseudoInverse {
    fn command(&mut self, sensed: &Sensed, goal: &Goal) -> RateCommand {
        let frames = self.robot.forward(&sensed.joint_positions);
        let tip = self.robot.tip();
        let re = frames.link_origin(tip);
        let jp = frames.point_jacobian(tip, &re);
        let j = DMatrix::from_fn(3, jp.ncols(), |r, c| jp[(r, c)]);
        let v = goal.velocity + (goal.position - re) * self.gain;
        let jjt = &j * j.transpose();
        let y = jjt
            .lu()
            .solve(&DVector::from_column_slice(v.as_slice()))
            .expect("the arm is not singular on this task");
        let rates = j.transpose() * y;
        RateCommand::rates(rates.iter().copied().collect())
    }
}

/// Records the time stamp of every snapshot it was given.
struct Stamps(Vec<f64>);

impl Controller for Stamps {
    fn command(&mut self, sensed: &Sensed, _: &Goal) -> RateCommand {
        self.0.push(sensed.time);
        RateCommand::rates(vec![0.0; sensed.joint_rates.len()])
    }
}

#[test]
fn a_held_arm_is_hit_by_the_crossing_ball_and_the_judge_says_so() {
    for engine in ["rapier", "kinematic"] {
        let w = world("crossing", &[&format!("sim.engine={engine}")]);
        let mut runner = Runner::new(&w).with_controller(Box::new(Hold));
        let mut statuses = Vec::new();
        while !runner.finished() {
            statuses.push(runner.step().command.report.status);
        }
        let held = runner.finish();
        assert_eq!(held.controller, "hold");
        assert!(statuses.iter().all(|s| *s == Status::NoQp), "{engine}");
        assert!(
            !held.collision_free,
            "{engine}: the ball passes through the arm"
        );
        let contact = held.first_contact.as_ref().expect("a first contact");
        assert_eq!(contact.obstacle, "crosser", "{engine}");
        // counted as no solve at all, not as failed ones
        let unsolved = held.infeasible_steps + held.not_converged_steps + held.not_built_steps;
        assert_eq!(
            (unsolved, held.rejected_answers, held.fallback_steps),
            (0, 0, 0)
        );
        // the built-in controller on the same world, the same judge
        let qp = clearance::run(&w, None).unwrap();
        assert_eq!(qp.controller, "qp");
        assert!(qp.collision_free, "{engine}: {:?}", qp.first_contact);
    }
}

#[test]
fn a_tracker_of_the_users_own_keeps_the_task_and_writes_the_run_folder() {
    // the paper's circle with no obstacle in reach: the pseudo-inverse tracks it
    let w = world("paper_circle", &["sim.engine=kinematic"]);
    let ctrl = PseudoInverse {
        robot: w.robot.clone(),
        gain: w.controller.feedback_gain,
    };
    let dir = tempfile::tempdir().unwrap();
    let runner = Runner::new(&w).with_controller(Box::new(ctrl));
    let s = run_into(runner, dir.path(), &mut []).unwrap();
    assert_eq!(s.controller, "custom");
    assert!(s.max_tracking_error < 1e-3, "{}", s.max_tracking_error);
    assert!(s.task.kept);
    // the judge's clearances come from the bodies: without avoidance it comes closer to
    // the obstacles than the paper's scheme lets it
    let qp = clearance::run(&w, None).unwrap();
    assert!(
        s.min_clearance.overall < qp.min_clearance.overall,
        "{} vs {}",
        s.min_clearance.overall,
        qp.min_clearance.overall
    );
    let trace = Trace::read(&dir.path().join(TRACE)).unwrap();
    let status = trace.text("status").unwrap();
    assert_eq!(status.len(), s.steps + 1);
    assert!(
        status[1..].iter().all(|v| v == "no_qp"),
        "{:?}",
        &status[..3]
    );
}

#[test]
fn a_controller_sees_the_snapshot_of_latency_steps_ago() {
    let w = world(
        "crossing",
        &[
            "sim.engine=kinematic",
            "sim.duration=0.1",
            "sim.latency_steps=3",
        ],
    );
    let mut stamps = Stamps(Vec::new());
    let mut runner = Runner::new(&w).with_controller(Box::new(&mut stamps));
    let mut truth = Vec::new();
    while !runner.finished() {
        truth.push(runner.truth().exact.time);
        runner.step();
    }
    drop(runner);
    assert_eq!(stamps.0.len(), truth.len());
    for (k, (seen, now)) in stamps.0.iter().zip(&truth).enumerate() {
        let want = (*now - 3.0 * w.sim.dt).max(0.0);
        assert!(
            (seen - want).abs() < 1e-9,
            "step {k}: saw t {seen}, now {now}"
        );
    }
}

#[test]
fn a_caller_steps_the_run_with_its_own_rates_and_bad_ones_advance_nothing() {
    use clearance::run::RatesError;
    let w = world("crossing", &["sim.engine=kinematic", "sim.duration=0.1"]);
    let n = w.robot.dof();
    // the same holds as the Hold controller's, given step by step
    let mut runner = Runner::new(&w);
    assert_eq!(
        runner.step_with(vec![0.0; n - 1]).unwrap_err(),
        RatesError::Length {
            expected: n,
            got: n - 1
        }
    );
    let mut nan = vec![0.0; n];
    nan[2] = f64::NAN;
    let e = runner.step_with(nan).unwrap_err();
    assert!(matches!(e, RatesError::NonFinite { joint: 2, .. }), "{e}");
    assert_eq!(
        runner.truth().exact.time,
        0.0,
        "a refused step moves nothing"
    );
    let mut times = Vec::new();
    while !runner.finished() {
        let goal = runner.goal_now();
        assert!(goal.position.iter().all(|v| v.is_finite()));
        times.push(runner.step_with(vec![0.0; n]).unwrap().time);
    }
    assert!(matches!(
        runner.step_with(vec![0.0; n]),
        Err(RatesError::Finished { .. })
    ));
    let stepped = runner.finish();
    assert_eq!(stepped.controller, "external");
    let mut held = Runner::new(&w).with_controller(Box::new(Hold));
    let mut held_times = Vec::new();
    while !held.finished() {
        held_times.push(held.step().time);
    }
    let held = held.finish();
    assert_eq!(times, held_times);
    assert_eq!(stepped.min_clearance.overall, held.min_clearance.overall);
    assert_eq!(stepped.max_tracking_error, held.max_tracking_error);
}
