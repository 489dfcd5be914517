//! Distances between the arm's own links: which pairs can collide, and their signed
//! distances on the measured link poses each step.

use super::SelfTouch;
use super::distance::proximity;
use super::{PlacedShape, SceneShapes};
use crate::control::{FAR, Proximity, SelfDistance};
use crate::robot::Robot;
use nalgebra::Isometry3;

/// The link pairs (a < b) checked for self-collision: both with collision shapes, more
/// than one movable joint apart (a joint's two links always touch at the joint, links
/// fixed together never move apart), and apart at the reference pose `q_ref` (the
/// arm's zero pose: pairs whose shapes overlap there overlap by design).
pub fn self_collision_pairs(
    robot: &Robot,
    links: &[Vec<PlacedShape>],
    q_ref: &[f64],
) -> Vec<(usize, usize)> {
    let poses = robot.forward(q_ref).links;
    // movable[i]: movable joints among joints[..i], so the count between links a < b
    // is movable[b] - movable[a] (O(1) per pair: O(n²) in all, not O(n³))
    let mut movable = Vec::with_capacity(robot.joints.len() + 1);
    movable.push(0usize);
    for j in &robot.joints {
        movable.push(movable[movable.len() - 1] + usize::from(j.kind.is_movable()));
    }
    // each link's shapes' bounding spheres at the reference pose
    let spheres: Vec<Vec<(nalgebra::Point3<f64>, f64)>> = links
        .iter()
        .zip(&poses)
        .map(|(shapes, pose)| {
            shapes
                .iter()
                .map(|s| (pose * s.bound.0, s.bound.1))
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for a in 0..links.len() {
        for b in a + 1..links.len() {
            if links[a].is_empty() || links[b].is_empty() || movable[b] - movable[a] <= 1 {
                continue;
            }
            // bounding spheres apart: the shapes are apart, no exact query needed
            let may_touch = spheres[a].iter().any(|(ca, ra)| {
                spheres[b]
                    .iter()
                    .any(|(cb, rb)| (ca - cb).norm() <= ra + rb)
            });
            let apart =
                !may_touch || closest(links, &poses, a, b).is_none_or(|(p, _)| p.distance > 0.0);
            if apart {
                out.push((a, b));
            }
        }
    }
    out
}

/// The zero pose clamped into the joint limits: the reference for
/// [`self_collision_pairs`].
pub fn reference_pose(robot: &Robot) -> Vec<f64> {
    robot
        .limits()
        .iter()
        .map(|l| 0.0_f64.clamp(l.lower, l.upper))
        .collect()
}

/// The closest shapes of links `a` and `b` at `poses`: the proximity and `a`'s radius.
fn closest(
    links: &[Vec<PlacedShape>],
    poses: &[Isometry3<f64>],
    a: usize,
    b: usize,
) -> Option<(Proximity, f64)> {
    let mut best: Option<(Proximity, f64)> = None;
    for sa in &links[a] {
        for sb in &links[b] {
            if let Some(p) = proximity(
                &(poses[a] * sa.local),
                &sa.shape,
                &(poses[b] * sb.local),
                &sb.shape,
                FAR,
            ) && best.as_ref().is_none_or(|x| p.distance < x.0.distance)
            {
                best = Some((p, sa.radius));
            }
        }
    }
    best
}

/// Signed distances of the candidate `pairs` at `poses`, one per shape pair whose
/// bounding spheres come within `range`, each exact (so every shape pair closer than
/// `range` is here, each its own critical point); other shape pairs are skipped at the
/// cost of a sphere test.
pub fn measure_self(
    links: &[Vec<PlacedShape>],
    poses: &[Isometry3<f64>],
    pairs: &[(usize, usize)],
    range: f64,
) -> Vec<SelfDistance> {
    // Each shape's bounding-sphere centre in the world, once, flat (link i's shapes
    // from start[i]); a shape's world pose only where a pair passes the sphere test.
    let mut start = Vec::with_capacity(links.len() + 1);
    let mut centres = Vec::new();
    for (shapes, pose) in links.iter().zip(poses) {
        start.push(centres.len());
        centres.extend(shapes.iter().map(|s| pose * s.bound.0));
    }
    start.push(centres.len());
    let mut out = Vec::new();
    for &(a, b) in pairs {
        let (ca, cb) = (
            &centres[start[a]..start[a + 1]],
            &centres[start[b]..start[b + 1]],
        );
        for (si, (sa, ca)) in links[a].iter().zip(ca).enumerate() {
            let mut pa = None;
            for (oi, (sb, cb)) in links[b].iter().zip(cb).enumerate() {
                let lb = (ca - cb).norm() - sa.bound.1 - sb.bound.1;
                if lb >= range {
                    continue;
                }
                let pa = pa.get_or_insert_with(|| poses[a] * sa.local);
                let pb = poses[b] * sb.local;
                if let Some(p) = proximity(pa, &sa.shape, &pb, &sb.shape, FAR) {
                    out.push(SelfDistance {
                        link: a,
                        shape: si,
                        other: b,
                        other_shape: oi,
                        proximity: p,
                        radius: sa.radius,
                    });
                }
            }
        }
    }
    out
}

/// The arm's self distances and touches at `poses`, on the scene's self-collision
/// pairs: what both engines add to a measurement.
pub fn measure_arm(
    shapes: &SceneShapes,
    poses: &[Isometry3<f64>],
    range: f64,
) -> (Vec<SelfDistance>, Vec<SelfTouch>) {
    let pairs = measure_self(&shapes.links, poses, &shapes.self_pairs, range);
    let touches = self_touches_of(&pairs);
    (pairs, touches)
}

/// The touching shape pairs: signed distance ≤ 0.
pub fn self_touches_of(pairs: &[SelfDistance]) -> Vec<SelfTouch> {
    pairs
        .iter()
        .filter(|p| p.proximity.distance <= 0.0)
        .map(|p| SelfTouch {
            link: p.link,
            shape: p.shape,
            other: p.other,
            other_shape: p.other_shape,
            depth: -p.proximity.distance,
        })
        .collect()
}
