//! The paper's circle as the world file gives it: radius, plane, time law and closure,
//! each checked with independent geometry (centre, plane normal, angle in the plane).

use clearance::trajectory::Task;
use clearance::world::World;
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;

struct Circle {
    task: Task,
    r0: Point3<f64>,
    r: f64,
    alpha: f64,
    big_t: f64,
}

/// The paper world's task and start point; the numbers are the paper's (Section IV).
fn paper() -> Circle {
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/paper_circle.toml"
    ))
    .unwrap();
    let Task::Circle {
        radius,
        tilt_x,
        duration,
    } = w.task
    else {
        panic!("the paper world's task is a circle: {:?}", w.task)
    };
    assert_eq!(radius, 0.2, "r = 0.2 m");
    assert!((tilt_x - PI / 6.0).abs() < 1e-15, "α = π/6, got {tilt_x}");
    assert_eq!(duration, 10.0, "T = 10 s");
    let r0 = w.robot.end_effector(&w.initial_joints);
    Circle {
        task: w.task.clone(),
        r0,
        r: radius,
        alpha: tilt_x,
        big_t: duration,
    }
}

impl Circle {
    fn centre(&self) -> Point3<f64> {
        self.r0 - Vector3::new(self.r, 0.0, 0.0)
    }
    /// Normal of the plane: z rotated by α about x.
    fn normal(&self) -> Vector3<f64> {
        Vector3::new(0.0, -self.alpha.sin(), self.alpha.cos())
    }
    /// In-plane unit vectors: x, and y rotated by α about x.
    fn basis(&self) -> (Vector3<f64>, Vector3<f64>) {
        (
            Vector3::x(),
            Vector3::new(0.0, self.alpha.cos(), self.alpha.sin()),
        )
    }
    /// Angle of rd(t) about the centre, from r0's direction.
    fn angle(&self, p: &Point3<f64>) -> f64 {
        let (e1, e2) = self.basis();
        let d = p - self.centre();
        d.dot(&e2).atan2(d.dot(&e1))
    }
}

#[test]
fn every_point_is_at_radius_r_from_the_centre_in_the_tilted_plane() {
    let c = paper();
    let n = c.normal();
    assert!((n.norm() - 1.0).abs() < 1e-15);
    // the normal is perpendicular to x and at π/6 from z
    assert!((n.dot(&Vector3::z()) - (PI / 6.0).cos()).abs() < 1e-15);
    let steps = 4000;
    for k in 0..=steps {
        let t = c.big_t * k as f64 / steps as f64;
        let (p, v) = c.task.desired(&c.r0, t);
        let d = p - c.centre();
        assert!(
            (d.norm() - c.r).abs() < 1e-12,
            "t = {t}: {} m from the centre",
            d.norm()
        );
        assert!(
            (p - c.r0).dot(&n).abs() < 1e-12,
            "t = {t}: {} m off the plane",
            (p - c.r0).dot(&n)
        );
        // the velocity is tangent: in the plane and perpendicular to the radius
        assert!(
            v.dot(&n).abs() < 1e-12,
            "t = {t}: velocity leaves the plane"
        );
        assert!(v.dot(&d).abs() < 1e-12, "t = {t}: velocity not tangent");
    }
}

#[test]
fn the_angle_follows_two_pi_sin_squared_and_closes_the_circle() {
    let c = paper();
    let steps = 4000;
    let mut unwrapped = 0.0;
    let mut prev = 0.0;
    let mut bins = [false; 72];
    for k in 0..=steps {
        let t = c.big_t * k as f64 / steps as f64;
        let (p, v) = c.task.desired(&c.r0, t);
        let a = c.angle(&p);
        let mut da = a - prev;
        if da > PI {
            da -= 2.0 * PI;
        } else if da < -PI {
            da += 2.0 * PI;
        }
        assert!(da >= -1e-12, "t = {t}: the point moves backwards ({da})");
        unwrapped += da;
        prev = a;
        bins[((a.rem_euclid(2.0 * PI)) / (2.0 * PI) * 72.0) as usize % 72] = true;
        // φ(t) = 2π sin²(πt/(2T)), φ'(t) = (π²/T) sin(πt/T)
        let phi = 2.0 * PI * (PI * t / (2.0 * c.big_t)).sin().powi(2);
        assert!(
            (unwrapped - phi).abs() < 1e-9,
            "t = {t}: angle {unwrapped}, want {phi}"
        );
        let speed = c.r * PI * PI / c.big_t * (PI * t / c.big_t).sin();
        assert!(
            (v.norm() - speed.abs()).abs() < 1e-12,
            "t = {t}: speed {}, want {speed}",
            v.norm()
        );
    }
    assert!(
        (unwrapped - 2.0 * PI).abs() < 1e-9,
        "the path turns {unwrapped} rad, not 2π"
    );
    assert!(
        bins.iter().all(|b| *b),
        "some 5° sectors of the circle are never visited"
    );
    // start and end at r0, at rest; half way at the far side r0 − 2r x
    let (p0, v0) = c.task.desired(&c.r0, 0.0);
    let (p1, v1) = c.task.desired(&c.r0, c.big_t);
    assert!((p0 - c.r0).norm() < 1e-15 && v0.norm() < 1e-15);
    assert!(
        (p1 - c.r0).norm() < 1e-12,
        "the end {p1} is not r0 {}",
        c.r0
    );
    assert!(v1.norm() < 1e-12);
    let (ph, _) = c.task.desired(&c.r0, c.big_t / 2.0);
    let far = c.r0 - Vector3::new(2.0 * c.r, 0.0, 0.0);
    assert!((ph - far).norm() < 1e-12, "half way at {ph}, want {far}");
    // a quarter of the angle (π/2) at t with sin²(πt/2T) = 1/4, i.e. t = T/3:
    // the point r0 + [−r, r cos α, r sin α]
    let (pq, _) = c.task.desired(&c.r0, c.big_t / 3.0);
    let want = c.r0 + Vector3::new(-c.r, c.r * c.alpha.cos(), c.r * c.alpha.sin());
    assert!((pq - want).norm() < 1e-12, "at T/3: {pq}, want {want}");
    // held after the end
    let (pa, va) = c.task.desired(&c.r0, c.big_t + 3.0);
    assert!((pa - c.r0).norm() < 1e-12 && va.norm() < 1e-12);
}

#[test]
fn the_run_follows_the_same_circle() {
    // the trace's rd columns are this circle about the arm's start point
    let c = paper();
    let w = World::load_with(
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/paper_circle.toml"),
        &["sim.duration=2.0".to_string()],
    )
    .unwrap();
    let mut buf = Vec::new();
    clearance::run::run(&w, Some(&mut buf)).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (ct, cx, cy, cz) = (at("time"), at("rd_x"), at("rd_y"), at("rd_z"));
    let mut rows = 0;
    for l in lines {
        let cells: Vec<f64> = l
            .split(',')
            .map(|s| s.parse().unwrap_or(f64::NAN))
            .collect();
        let p = Point3::new(cells[cx], cells[cy], cells[cz]);
        let t = cells[ct];
        assert!(
            ((p - c.centre()).norm() - c.r).abs() < 1e-6,
            "t = {t}: rd {p} is not on the circle"
        );
        assert!(
            (p - c.r0).dot(&c.normal()).abs() < 1e-6,
            "t = {t}: off the plane"
        );
        rows += 1;
    }
    assert!(rows >= 390, "only {rows} rows");
}
