//! Signed distances on the scene's parry shapes: the query both engines and the
//! world's start check use, and the per-step link–obstacle measurement.

use super::SceneShapes;
use super::convert::{from_vec, to_pose};
use crate::control::{FAR, PairDistance, Proximity, Touch};
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::SharedShape;

/// parry's `contact` query: signed distance (valid also when penetrating), witness
/// points, and the unit normal from shape 2 toward shape 1. `None` when farther than
/// `max_distance`.
pub fn proximity(
    pose1: &Isometry3<f64>,
    s1: &SharedShape,
    pose2: &Isometry3<f64>,
    s2: &SharedShape,
    max_distance: f64,
) -> Option<Proximity> {
    let c = query::contact(
        &to_pose(pose1),
        s1.as_ref(),
        &to_pose(pose2),
        s2.as_ref(),
        max_distance,
    )
    .ok()??;
    let n1 = from_vec(c.normal1);
    Some(Proximity {
        distance: c.dist,
        point1: Point3::from(from_vec(c.point1)),
        point2: Point3::from(from_vec(c.point2)),
        normal: -n1,
    })
}

/// Signed distances between links and obstacles (closest shape per pair), exact for
/// every pair closer than `range` and for each obstacle's closest link, so per-obstacle
/// clearance is exact. Other pairs are skipped when a bounding-sphere lower bound
/// already rules them out. `velocity_at(j, p)` gives obstacle j's point velocity.
pub fn measure_pairs(
    shapes: &SceneShapes,
    link_poses: &[Isometry3<f64>],
    obstacle_poses: &[Isometry3<f64>],
    range: f64,
    velocity_at: impl Fn(usize, &Point3<f64>) -> Vector3<f64>,
) -> Vec<PairDistance> {
    let mut out = Vec::new();
    let mut order: Vec<(f64, usize)> = Vec::with_capacity(link_poses.len());
    for (j, (op, ob)) in obstacle_poses.iter().zip(&shapes.obstacles).enumerate() {
        let (oc, orad) = (op * ob.bound.0, ob.bound.1);
        order.clear();
        for (li, pose) in link_poses.iter().enumerate() {
            let lb = shapes.links[li]
                .iter()
                .map(|s| (pose * s.bound.0 - oc).norm() - s.bound.1 - orad)
                .fold(f64::INFINITY, f64::min);
            if lb.is_finite() {
                order.push((lb, li));
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut closest = FAR;
        for &(lb, li) in &order {
            if lb >= range && lb >= closest {
                break;
            }
            let mut best: Option<(Proximity, f64)> = None;
            for s in &shapes.links[li] {
                if let Some(p) =
                    proximity(&(link_poses[li] * s.local), &s.shape, op, &ob.shape, FAR)
                    && best.as_ref().is_none_or(|b| p.distance < b.0.distance)
                {
                    best = Some((p, s.radius));
                }
            }
            if let Some((p, radius)) = best {
                closest = closest.min(p.distance);
                out.push(PairDistance {
                    link: li,
                    obstacle: j,
                    obstacle_velocity: velocity_at(j, &p.point2),
                    proximity: p,
                    radius,
                });
            }
        }
    }
    out
}

/// The touches the distances show: every pair at signed distance ≤ 0, in pair order,
/// with its depth (no force: an engine adds the forces it measured).
pub fn touches_of(pairs: &[PairDistance]) -> Vec<Touch> {
    pairs
        .iter()
        .filter(|pd| pd.proximity.distance <= 0.0)
        .map(|pd| Touch {
            link: pd.link,
            obstacle: pd.obstacle,
            depth: -pd.proximity.distance,
            force: 0.0,
        })
        .collect()
}
