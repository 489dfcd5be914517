//! Signed distances on the scene's parry shapes: the query both engines and the
//! world's start check use, the per-step link–obstacle measurement, and each
//! obstacle's exact clearance for the reports.

use super::SceneShapes;
use super::broad_phase::LinkBounds;
use super::exact_distance::{exact_proximity, needs_exact, parry_contact};
use crate::control::{FAR, Measurement, PairDistance, Proximity, Touch};
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::parry::shape::SharedShape;

/// Signed distance between two of the scene's shapes [m] (valid also when penetrating),
/// witness points on each surface (world), and the unit normal from shape 2 toward
/// shape 1; `None` when farther than `max_distance` [m]. A capsule or cylinder against
/// anything but a ball is measured by [`exact_proximity`] (parry's query over-estimates
/// those separations by up to ~20 µm); every other pair by parry's `contact` query,
/// exact there.
pub fn proximity(
    pose1: &Isometry3<f64>,
    s1: &SharedShape,
    pose2: &Isometry3<f64>,
    s2: &SharedShape,
    max_distance: f64,
) -> Option<Proximity> {
    let (s1, s2) = (s1.as_ref(), s2.as_ref());
    if needs_exact(s1, s2) {
        exact_proximity(pose1, s1, pose2, s2, max_distance)
    } else {
        parry_contact(pose1, s1, pose2, s2, max_distance)
    }
}

/// Signed distances between links and obstacles (closest shape per pair) for every
/// pair whose bounds come within `range` (the broad phase), each exact: so every pair
/// closer than `range` is there, and an obstacle farther than `range` from the arm
/// has none (its clearance: [`clearances`]). `velocity_at(j, p)` gives obstacle j's
/// point velocity.
pub fn measure_pairs(
    shapes: &SceneShapes,
    link_poses: &[Isometry3<f64>],
    obstacle_poses: &[Isometry3<f64>],
    range: f64,
    velocity_at: impl Fn(usize, &Point3<f64>) -> Vector3<f64>,
) -> Vec<PairDistance> {
    let bounds = LinkBounds::new(shapes, link_poses);
    let mut out = Vec::new();
    for (j, (op, ob)) in obstacle_poses.iter().zip(&shapes.obstacles).enumerate() {
        let (oc, orad) = (op * ob.bound.0, ob.bound.1);
        if bounds.arm_bound(&oc, orad) >= range {
            continue;
        }
        for (li, pose) in link_poses.iter().enumerate() {
            if bounds.link_bound(li, &oc, orad) >= range
                || bounds.shape_bounds(li, &oc, orad).all(|lb| lb >= range)
            {
                continue;
            }
            let link = (li, pose);
            if let Some((p, radius)) = closest_shape(shapes, &bounds, link, op, j, FAR) {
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

/// Each obstacle's exact clearance [m]: its smallest signed distance to any link shape
/// ([`FAR`] when none is closer). Taken from the measured pairs where one is closer
/// than the measuring range (no unmeasured link can be that close); otherwise by
/// exact queries, links in the order of their bounds, until no bound is below the
/// closest found. Far obstacles thus cost their queries only where a clearance is
/// reported, not in the control step.
pub fn clearances(shapes: &SceneShapes, m: &Measurement) -> Vec<f64> {
    let mut clear = vec![FAR; m.obstacle_poses.len()];
    for pd in &m.pairs {
        clear[pd.obstacle] = clear[pd.obstacle].min(pd.proximity.distance);
    }
    let links = m.link_poses.len();
    let mut measured = vec![false; links * clear.len()];
    for pd in &m.pairs {
        measured[pd.obstacle * links + pd.link] = true;
    }
    let bounds = LinkBounds::new(shapes, &m.link_poses);
    let mut order: Vec<(f64, usize)> = Vec::with_capacity(links);
    for (j, (op, ob)) in m.obstacle_poses.iter().zip(&shapes.obstacles).enumerate() {
        if clear[j] < m.range {
            continue;
        }
        let (oc, orad) = (op * ob.bound.0, ob.bound.1);
        order.clear();
        for li in 0..links {
            // A measured pair is already in clear[j].
            if measured[j * links + li] {
                continue;
            }
            let lb = bounds
                .shape_bounds(li, &oc, orad)
                .fold(f64::INFINITY, f64::min);
            if lb < clear[j] {
                order.push((lb, li));
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(lb, li) in &order {
            if lb >= clear[j] {
                break;
            }
            let link = (li, &m.link_poses[li]);
            if let Some((p, _)) = closest_shape(shapes, &bounds, link, op, j, clear[j]) {
                clear[j] = p.distance;
            }
        }
    }
    clear
}

/// The closest shape of link `(li, pose)` to obstacle `j` at `op`, if closer than
/// `below`: exact queries on the link's shapes whose bound is under the best so far.
/// Returns its proximity and the shape's radius.
fn closest_shape(
    shapes: &SceneShapes,
    bounds: &LinkBounds,
    (li, pose): (usize, &Isometry3<f64>),
    op: &Isometry3<f64>,
    j: usize,
    below: f64,
) -> Option<(Proximity, f64)> {
    let ob = &shapes.obstacles[j];
    let (oc, orad) = (op * ob.bound.0, ob.bound.1);
    let mut best: Option<(Proximity, f64)> = None;
    for (s, lb) in shapes.links[li]
        .iter()
        .zip(bounds.shape_bounds(li, &oc, orad))
    {
        let limit = best.as_ref().map_or(below, |b| b.0.distance);
        if lb >= limit {
            continue;
        }
        if let Some(p) = proximity(&(pose * s.local), &s.shape, op, &ob.shape, FAR)
            && p.distance < limit
        {
            best = Some((p, s.radius));
        }
    }
    best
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
