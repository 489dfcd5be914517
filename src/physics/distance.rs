//! Signed distances on the scene's parry shapes: the query both engines and the
//! world's start check use, the per-step link–obstacle measurement, and each
//! obstacle's exact clearance for the reports.

use super::SceneShapes;
use super::broad_phase::LinkBounds;
use super::exact_distance::{exact_proximity, needs_exact, parry_contact};
use super::{Touch, Truth};
use crate::control::{FAR, PairDistance, Proximity};
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::parry::shape::SharedShape;

/// Signed distance between two of the scene's shapes \[m\] (valid also when penetrating),
/// witness points on each surface (world), and the unit normal from shape 2 toward
/// shape 1; `None` when farther than `max_distance` \[m\]. A capsule or cylinder against
/// anything but a ball is measured by the private `exact_proximity` (parry's query
/// over-estimates those separations by up to ~20 µm); every other pair by parry's
/// `contact` query, exact there.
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

/// Signed distances between link shapes and obstacles, one per (link, shape, obstacle)
/// whose bounds come within `range` (the broad phase), each exact: so every shape
/// closer than `range` is there, each its own critical point (a link of several shapes
/// keeps a row on each, so the guarantee holds when its closest shape changes between
/// steps), and an obstacle farther than `range` from the arm has none (its clearance:
/// [`clearances`]). `velocity_at(j, p)` gives obstacle j's point velocity.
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
            if shapes.is_ignored(li, j) || bounds.link_bound(li, &oc, orad) >= range {
                continue;
            }
            for (si, (s, lb)) in shapes.links[li]
                .iter()
                .zip(bounds.shape_bounds(li, &oc, orad))
                .enumerate()
            {
                if lb >= range {
                    continue;
                }
                if let Some(p) = proximity(&(pose * s.local), &s.shape, op, &ob.shape, FAR) {
                    out.push(PairDistance {
                        link: li,
                        shape: si,
                        obstacle: j,
                        obstacle_velocity: velocity_at(j, &p.point2),
                        proximity: p,
                        radius: s.radius,
                    });
                }
            }
        }
    }
    out
}

/// Each obstacle's exact clearance \[m\]: its smallest signed distance to any link shape
/// ([`FAR`] when none is closer). Taken from the measured pairs where one is closer
/// than the measuring range (no unmeasured shape can be that close); otherwise by
/// exact queries on the unmeasured shapes in the order of their bounds, until no bound
/// is below the closest found. Far obstacles thus cost their queries only where a
/// clearance is reported, not in the control step.
pub fn clearances(shapes: &SceneShapes, truth: &Truth) -> Vec<f64> {
    closest_links(shapes, truth)
        .into_iter()
        .map(|(d, _)| d)
        .collect()
}

/// As [`clearances`], with the link each obstacle's clearance is to (`None` when no
/// link shape is closer than [`FAR`]).
pub fn closest_links(shapes: &SceneShapes, truth: &Truth) -> Vec<(f64, Option<usize>)> {
    let m = &truth.exact;
    let mut clear = vec![FAR; m.obstacle_poses.len()];
    let mut link: Vec<Option<usize>> = vec![None; clear.len()];
    for pd in &m.pairs {
        if pd.proximity.distance < clear[pd.obstacle] {
            clear[pd.obstacle] = pd.proximity.distance;
            link[pd.obstacle] = Some(pd.link);
        }
    }
    // Every obstacle measured closer than the range: nothing more to query (often so).
    if clear.iter().all(|&c| c < m.range) {
        return clear.into_iter().zip(link).collect();
    }
    // measured[j·S + offset[li] + si]: (link li, shape si, obstacle j) is in the pairs.
    let mut offset = Vec::with_capacity(shapes.links.len());
    let mut total = 0;
    for link in &shapes.links {
        offset.push(total);
        total += link.len();
    }
    let mut measured = vec![false; total * clear.len()];
    for pd in &m.pairs {
        measured[pd.obstacle * total + offset[pd.link] + pd.shape] = true;
    }
    let bounds = LinkBounds::new(shapes, &m.link_poses);
    let mut order: Vec<(f64, usize, usize)> = Vec::new();
    for (j, (op, ob)) in m.obstacle_poses.iter().zip(&shapes.obstacles).enumerate() {
        if clear[j] < m.range {
            continue;
        }
        let (oc, orad) = (op * ob.bound.0, ob.bound.1);
        order.clear();
        for li in 0..m.link_poses.len() {
            if shapes.is_ignored(li, j) {
                continue;
            }
            for (si, lb) in bounds.shape_bounds(li, &oc, orad).enumerate() {
                // A measured pair is already in clear[j].
                if lb < clear[j] && !measured[j * total + offset[li] + si] {
                    order.push((lb, li, si));
                }
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(lb, li, si) in &order {
            if lb >= clear[j] {
                break;
            }
            let s = &shapes.links[li][si];
            let pose = m.link_poses[li] * s.local;
            if let Some(p) = proximity(&pose, &s.shape, op, &ob.shape, clear[j])
                && p.distance < clear[j]
            {
                clear[j] = p.distance;
                link[j] = Some(li);
            }
        }
    }
    clear.into_iter().zip(link).collect()
}

/// The touches the distances show: every (link, shape, obstacle) at signed distance
/// ≤ 0, in pair order, with its depth (no force: an engine adds the forces it measured).
pub fn touches_of(pairs: &[PairDistance]) -> Vec<Touch> {
    pairs
        .iter()
        .filter(|pd| pd.proximity.distance <= 0.0)
        .map(|pd| Touch {
            link: pd.link,
            shape: pd.shape,
            obstacle: pd.obstacle,
            depth: -pd.proximity.distance,
            force: 0.0,
        })
        .collect()
}
