//! Reproducible QPs of the paper's sizes from real PA10 Jacobians, for the solver tests
//! and benches: independent random problems (cold starts) and smooth sequences like
//! consecutive control steps (warm starts).

use crate::qp::Qp;
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector, Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// One obstacle row: a point fixed on a link and a direction (scaled like C − O).
#[derive(Debug, Clone, Copy)]
struct ObstacleRow {
    link: usize,
    point: Point3<f64>,
    dir: Vector3<f64>,
    slack: f64,
}

impl ObstacleRow {
    fn random(robot: &Robot, rng: &mut ChaCha8Rng) -> ObstacleRow {
        let link = rng.random_range(2..robot.links.len());
        let point = Point3::new(0.05, 0.0, rng.random_range(0.0..0.4));
        let dir = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize()
            * rng.random_range(0.01..0.1);
        ObstacleRow {
            link,
            point,
            dir,
            slack: rng.random_range(0.0..0.02),
        }
    }
}

/// The QP at configuration `q`: min ½‖x‖², Je x = Je xa, rows dᵀJc x ≥ dᵀJc xa − slack‖·‖,
/// PA10 rate bounds. Feasible by construction (xa satisfies everything).
fn build(robot: &Robot, q: &[f64], anchor: &DVector<f64>, rows: &[ObstacleRow]) -> Qp {
    let limits = robot.limits();
    let f = robot.forward(q);
    let tip = robot.tip();
    let je = f.point_jacobian(tip, &f.link_origin(tip));
    let n = robot.dof();
    let p = rows.len();
    let mut fm = DMatrix::zeros(p + n, n);
    let mut lower = DVector::zeros(p + n);
    let mut upper = DVector::zeros(p + n);
    for (i, r) in rows.iter().enumerate() {
        let jc = f.point_jacobian(r.link, &(f.links[r.link] * r.point));
        let row = r.dir.transpose() * jc;
        fm.row_mut(i).copy_from(&row);
        lower[i] = row.dot(&anchor.transpose()) - r.slack * row.norm();
        upper[i] = f64::INFINITY;
    }
    for j in 0..n {
        fm[(p + j, j)] = 1.0;
        lower[p + j] = -limits[j].velocity;
        upper[p + j] = limits[j].velocity;
    }
    let b = &je * anchor;
    Qp::new(
        DMatrix::from_fn(3, n, |i, j| je[(i, j)]),
        DVector::from_column_slice(b.as_slice()),
        fm,
        lower,
        upper,
    )
    .expect("a sampled QP is well formed")
}

/// A random feasible QP: a random configuration within the joint limits, `obstacles`
/// rows on random link points, an anchor within 60 % of the rate limits.
pub fn random_qp(robot: &Robot, rng: &mut ChaCha8Rng, obstacles: usize) -> Qp {
    let limits = robot.limits();
    let q: Vec<f64> = limits
        .iter()
        .map(|l| rng.random_range(l.lower..l.upper))
        .collect();
    let anchor = DVector::from_fn(robot.dof(), |j, _| {
        0.6 * limits[j].velocity * rng.random_range(-1.0..1.0)
    });
    let rows: Vec<ObstacleRow> = (0..obstacles)
        .map(|_| ObstacleRow::random(robot, rng))
        .collect();
    build(robot, &q, &anchor, &rows)
}

/// `count` independent random QPs with `obstacles` rows each, from `seed`.
pub fn random_set(robot: &Robot, seed: u64, obstacles: usize, count: usize) -> Vec<Qp> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| random_qp(robot, &mut rng, obstacles))
        .collect()
}

/// `count` consecutive QPs one control period `dt` apart: the configuration, the anchor
/// rates and so every row move smoothly and periodically (the last QP leads back into
/// the first), as in a control loop. Joints swing ±0.1 rad once over the sequence.
pub fn sequence(robot: &Robot, seed: u64, obstacles: usize, count: usize, dt: f64) -> Vec<Qp> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let limits = robot.limits();
    let n = robot.dof();
    let period = count as f64 * dt;
    let centre: Vec<f64> = limits
        .iter()
        .map(|l| {
            0.5 * (l.lower + l.upper) + 0.25 * (l.upper - l.lower) * rng.random_range(-1.0..1.0)
        })
        .collect();
    let phase: Vec<f64> = (0..2 * n).map(|_| rng.random_range(0.0..TAU)).collect();
    let rows: Vec<ObstacleRow> = (0..obstacles)
        .map(|_| ObstacleRow::random(robot, &mut rng))
        .collect();
    (0..count)
        .map(|k| {
            let w = TAU * k as f64 * dt / period;
            let q: Vec<f64> = (0..n)
                .map(|j| centre[j] + 0.1 * (w + phase[j]).sin())
                .collect();
            let anchor = DVector::from_fn(n, |j, _| {
                0.4 * limits[j].velocity * (w + phase[n + j]).sin()
            });
            build(robot, &q, &anchor, &rows)
        })
        .collect()
}
