//! Desired end-effector paths (tasks) and obstacle motions: positions and velocities
//! agree with each other and pass through what the world file gives.

use clearance::trajectory::Motion;
use clearance::trajectory::Task;
use nalgebra::{Point3, Vector3};

fn assert_close(a: &Point3<f64>, b: &Point3<f64>, what: &str) {
    assert!((a - b).norm() < 1e-9, "{what}: {a} vs {b}");
}

/// The velocity equals the central difference of the position.
fn check_velocity(f: impl Fn(f64) -> (Point3<f64>, Vector3<f64>), ts: &[f64], what: &str) {
    for &t in ts {
        let h = 1e-6;
        let fd = (f(t + h).0 - f(t - h).0) / (2.0 * h);
        let v = f(t).1;
        assert!(
            (fd - v).norm() < 1e-5,
            "{what} at t = {t}: v {v} vs fd {fd}"
        );
    }
}

#[test]
fn task_waypoints_pass_their_points_and_stop_at_each() {
    let r0 = Point3::new(0.1, 0.0, 1.0);
    let points = vec![
        (1.0, Point3::new(0.2, 0.1, 1.0)),
        (3.0, Point3::new(0.2, -0.1, 0.9)),
    ];
    let task = Task::Waypoints {
        points: points.clone(),
    };
    assert_eq!(task.duration(), 3.0);
    assert_close(&task.desired(&r0, 0.0).0, &r0, "start");
    for (t, p) in &points {
        let (at, v) = task.desired(&r0, *t);
        assert_close(&at, p, "waypoint");
        assert!(v.norm() < 1e-9, "smooth stop at t = {t}: {v}");
    }
    assert_close(
        &task.desired(&r0, 10.0).0,
        &points[1].1,
        "held after the end",
    );
    check_velocity(
        |t| task.desired(&r0, t),
        &[0.3, 0.99, 1.5, 2.7],
        "task waypoints",
    );
}

#[test]
fn motion_waypoints_move_at_constant_speed_per_segment() {
    let p0 = Point3::new(0.0, 0.0, 0.5);
    let m = Motion::Waypoints {
        points: vec![
            (2.0, Point3::new(0.2, 0.0, 0.5)),
            (3.0, Point3::new(0.2, 0.3, 0.5)),
        ],
    };
    let (p, v) = m.at(&p0, 1.0);
    assert_close(&p, &Point3::new(0.1, 0.0, 0.5), "half way");
    assert!((v - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-12);
    let (_, v) = m.at(&p0, 2.5);
    assert!((v - Vector3::new(0.0, 0.3, 0.0)).norm() < 1e-12);
    let (p, v) = m.at(&p0, 5.0);
    assert_close(&p, &Point3::new(0.2, 0.3, 0.5), "held");
    assert_eq!(v, Vector3::zeros());
    check_velocity(|t| m.at(&p0, t), &[0.5, 1.7, 2.2, 2.9], "motion waypoints");
}

#[test]
fn circle_task_and_sine_motion_velocities_match_their_positions() {
    let r0 = Point3::new(0.0212, 0.0, 1.0446);
    let task = Task::Circle {
        radius: 0.2,
        tilt_x: std::f64::consts::FRAC_PI_6,
        duration: 10.0,
    };
    check_velocity(|t| task.desired(&r0, t), &[0.5, 2.5, 5.0, 9.5], "circle");
    assert_close(&task.desired(&r0, 10.0).0, &r0, "the circle closes");
    let m = Motion::Sine {
        amplitude: Vector3::new(0.1, 0.0, 0.05),
        period: 2.0,
    };
    check_velocity(|t| m.at(&r0, t), &[0.1, 0.7, 1.3], "sine");
}
