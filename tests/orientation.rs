//! Orientation tasks (m = 6): the angular Jacobian against finite differences of the
//! forward kinematics, the orientation path against its targets and its own derivative,
//! and the Panda holding or turning its hand in Rapier, judged on the simulated bodies.

use clearance::robot::Robot;
use clearance::run::{Runner, Summary};
use clearance::trajectory::{Orientation, rotation_error};
use clearance::world::World;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

const PANDA_READY: &str = "[0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]";

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn panda() -> World {
    World::load(root("worlds/panda_crossing.toml")).unwrap()
}

/// A Panda world without obstacles: `task` and `controller` are TOML lines.
fn panda_world(task: &str, controller: &str, expect: &str) -> World {
    let text = format!(
        r#"name = "panda_orientation"
[robot]
urdf = "../robots/panda/panda.urdf"
package_paths = ["../robots"]
base_link = "panda_link0"
tip_link = "panda_hand_tcp"
initial_joints = {PANDA_READY}

[task]
{task}

[controller]
feedback_gain = 20.0
{controller}

[sim]
dt = 0.005
{expect}
"#
    );
    World::from_str_with(&text, Path::new(&root("worlds/orientation.toml")), &[])
        .unwrap_or_else(|e| panic!("{e}"))
}

fn run(w: &World) -> (Summary, UnitQuaternion<f64>) {
    let mut r = Runner::new(w);
    while !r.finished() {
        r.step();
    }
    let end = r.truth().exact.link_poses[w.robot.tip()].rotation;
    (r.finish(), end)
}

/// The tool's start pose, from the URDF chain at the ready pose.
fn tool_start(robot: &Robot, q: &[f64]) -> (nalgebra::Point3<f64>, UnitQuaternion<f64>) {
    let f = robot.forward(q);
    let p = f.links[robot.tip()];
    (p.translation.vector.into(), p.rotation)
}

#[test]
fn angular_jacobian_matches_finite_differences_of_the_link_rotations() {
    let w = panda();
    let robot = &w.robot;
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let h = 1e-6;
    for _ in 0..50 {
        let q: Vec<f64> = robot
            .limits()
            .iter()
            .map(|l| rng.random_range(l.lower..l.upper))
            .collect();
        let f = robot.forward(&q);
        for link in 1..robot.links.len() {
            let jw = f.angular_jacobian(link);
            for k in 0..q.len() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                let rp = robot.forward(&qp).links[link].rotation;
                let rm = robot.forward(&qm).links[link].rotation;
                // ω = d/dθk of the rotation, as a world-frame rotation vector.
                let fd = (rp * rm.inverse()).scaled_axis() / (2.0 * h);
                let col = jw.column(k);
                assert!(
                    (fd - col).norm() < 1e-6,
                    "link {link} joint {k}: Jω {col:?} vs finite difference {fd:?}"
                );
            }
        }
    }
}

#[test]
fn orientation_waypoints_reach_each_target_and_their_rate_is_the_derivative() {
    let start = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
    let a = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.8) * start;
    let b = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -0.5) * a;
    let path = Orientation::Waypoints(vec![(1.0, a), (3.0, b)]);
    let at = |t: f64| path.desired(&start, t).unwrap();
    assert!(at(0.0).0.angle_to(&start) < 1e-12, "starts at the start");
    assert!(at(1.0).0.angle_to(&a) < 1e-12, "reaches a at t = 1");
    assert!(at(3.0).0.angle_to(&b) < 1e-12, "reaches b at t = 3");
    assert!(at(7.0).0.angle_to(&b) < 1e-12, "holds b after the end");
    assert!(at(7.0).1.norm() == 0.0, "at rest after the end");
    // Halfway through the first segment (smoothstep 1/2): half the 0.8 rad turn about z.
    let half = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.4) * start;
    assert!(at(0.5).0.angle_to(&half) < 1e-12, "halfway");
    let h = 1e-6;
    for t in [0.2, 0.5, 0.9, 1.5, 2.0, 2.8] {
        let fd = rotation_error(&at(t + h).0, &at(t - h).0) / (2.0 * h);
        assert!(
            (fd - at(t).1).norm() < 1e-6,
            "t = {t}: ω_d {:?} vs finite difference {fd:?}",
            at(t).1
        );
    }
    let hold = Orientation::Hold.desired(&start, 2.0).unwrap();
    assert!(hold.0 == start && hold.1 == Vector3::zeros());
    assert!(Orientation::Free.desired(&start, 2.0).is_none());
}

/// A 0.15 m line while the tool keeps its start orientation: with `orientation = "hold"`
/// the hand stays within 1 mrad of it in Rapier; free, the paper's m = 3 task lets it turn.
#[test]
fn holding_the_orientation_keeps_the_simulated_hand_turned_as_at_the_start() {
    let w0 = panda();
    let (r0, _) = tool_start(&w0.robot, &w0.initial_joints);
    let to = format!("[{}, {}, {}]", r0.x + 0.1, r0.y + 0.1, r0.z - 0.05);
    let line = format!("type = \"line\"\nto = {to}\nduration = 2.0");
    for solver in ["sdnn", "dnn", "clarabel"] {
        let w = panda_world(
            &format!("{line}\norientation = \"hold\""),
            &format!("solver = \"{solver}\""),
            "[expect]\nmax_orientation_error = 0.001\nmax_tracking_error = 0.001",
        );
        let (s, _) = run(&w);
        let e = s
            .max_orientation_error
            .expect("an orientation task reports it");
        assert!(s.passed(), "{solver}: {:?}", s.expectations);
        assert!(e < 0.001, "{solver}: max orientation error {e} rad");
        assert_eq!(s.infeasible_steps + s.not_built_steps, 0, "{solver}");
    }
    let free = panda_world(&line, "", "");
    let (s, end) = run(&free);
    assert!(
        s.max_orientation_error.is_none(),
        "free: no orientation figure"
    );
    let turned = end.angle_to(&tool_start(&free.robot, &free.initial_joints).1);
    assert!(
        turned > 0.1,
        "with a free orientation the minimum-norm rates turn the hand ({turned} rad)"
    );
}

/// Waypoints with one rpy each: the simulated hand ends at the last target, computed here
/// from the rpy by Rz(yaw)·Ry(pitch)·Rx(roll).
#[test]
fn per_waypoint_orientations_are_tracked_to_the_last_target() {
    let w0 = panda();
    let (r0, start) = tool_start(&w0.robot, &w0.initial_joints);
    let rpy0 = start.euler_angles();
    let (r1, p1, y1) = (rpy0.0, rpy0.1 + 0.2, rpy0.2 + 0.4);
    let (r2, p2, y2) = (rpy0.0 - 0.2, rpy0.1, rpy0.2 - 0.3);
    let task = format!(
        "type = \"waypoints\"\npoints = [[1.5, {}, {}, {}], [3.0, {}, {}, {}]]\norientation = [[{r1}, {p1}, {y1}], [{r2}, {p2}, {y2}]]",
        r0.x + 0.05,
        r0.y - 0.1,
        r0.z,
        r0.x,
        r0.y,
        r0.z + 0.05,
    );
    let mut w = panda_world(&task, "", "[expect]\nmax_orientation_error = 0.002");
    w.sim.duration = 4.0;
    let (s, end) = run(&w);
    assert!(s.passed(), "{:?}", s.expectations);
    let rx = |a: f64| {
        Rotation3::from_matrix(&Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            a.cos(),
            -a.sin(),
            0.0,
            a.sin(),
            a.cos(),
        ))
    };
    let ry = |a: f64| {
        Rotation3::from_matrix(&Matrix3::new(
            a.cos(),
            0.0,
            a.sin(),
            0.0,
            1.0,
            0.0,
            -a.sin(),
            0.0,
            a.cos(),
        ))
    };
    let rz = |a: f64| {
        Rotation3::from_matrix(&Matrix3::new(
            a.cos(),
            -a.sin(),
            0.0,
            a.sin(),
            a.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        ))
    };
    let target = rz(y2) * ry(p2) * rx(r2);
    let got = end.to_rotation_matrix();
    let angle = (got * target.inverse()).angle();
    assert!(
        angle < 2e-4,
        "the hand ends {angle} rad from the last target"
    );
    // The turn between the two targets is real: the hand did move through it.
    let first = rz(y1) * ry(p1) * rx(r1);
    assert!((first * target.inverse()).angle() > 0.3);
}

#[test]
fn orientation_keys_that_cannot_apply_are_errors_naming_the_key() {
    let cases = [
        (
            "type = \"hold\"\nduration = 1.0\norientation = [[0.0, 0.0, 0.0]]",
            "",
            "needs type = \"waypoints\"",
        ),
        (
            "type = \"waypoints\"\npoints = [[1.0, 0.3, 0.0, 0.5]]\norientation = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]",
            "",
            "got 2 orientations for 1 waypoints",
        ),
        (
            "type = \"hold\"\nduration = 1.0\norientation = \"fixed\"",
            "",
            "orientation must be \"free\", \"hold\"",
        ),
        (
            "type = \"waypoints\"\npoints = [[1.0, 0.3, 0.0, 0.5]]\norientation = [[0.0, 0.0]]",
            "",
            "each entry is [roll, pitch, yaw]",
        ),
        (
            "type = \"hold\"\nduration = 1.0",
            "[expect]\nmax_orientation_error = 0.1",
            "needs a task orientation",
        ),
    ];
    for (task, expect, want) in cases {
        let text = format!(
            "name = \"bad\"\n[robot]\nurdf = \"../robots/panda/panda.urdf\"\npackage_paths = [\"../robots\"]\nbase_link = \"panda_link0\"\ntip_link = \"panda_hand_tcp\"\ninitial_joints = {PANDA_READY}\n[task]\n{task}\n{expect}\n"
        );
        let e = World::from_str_with(&text, Path::new(&root("worlds/bad.toml")), &[])
            .expect_err(task)
            .to_string();
        assert!(e.contains(want), "{task}: {e}");
    }
}

/// A hand 2 rad off its target orientation is turned at the capped rate: the commanded
/// ω = Jω θ̇ has the cap's size (1 rad/s by default) along the error's axis.
#[test]
fn the_orientation_feedback_is_capped() {
    use clearance::control::{Controller, QpController, Sensed};
    use clearance::trajectory::Goal;
    let w = panda_world(
        "type = \"hold\"\nduration = 1.0\norientation = \"hold\"",
        "",
        "",
    );
    let q = w.initial_joints.clone();
    let f = w.robot.forward(&q);
    let tip = w.robot.tip();
    let m = Sensed {
        time: 0.0,
        joint_positions: q.clone(),
        joint_rates: vec![0.0; q.len()],
        link_poses: f.links.clone(),
        obstacle_poses: vec![],
        range: 0.1,
        pairs: vec![],
        self_pairs: vec![],
    };
    let start = f.links[tip];
    let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
    let target = UnitQuaternion::from_scaled_axis(axis * 2.0) * start.rotation;
    let goal = Goal {
        position: start.translation.vector.into(),
        velocity: Vector3::zeros(),
        orientation: Some((target, Vector3::zeros())),
    };
    let mut c = QpController::new(&w.controller, &w.robot, w.sim.dt);
    let cmd = c.command(&m, &goal);
    let rates = nalgebra::DVector::from_vec(cmd.rates.clone());
    let omega = f.angular_jacobian(tip) * &rates;
    assert!((omega.norm() - 1.0).abs() < 1e-6, "|ω| = {}", omega.norm());
    assert!(
        (omega.normalize() - axis).norm() < 1e-6,
        "ω along the error axis"
    );
}
