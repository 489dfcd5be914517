//! Signed distances that parry's `contact` query gets wrong by micrometres: a capsule or
//! a cylinder against a cuboid, a convex hull, a capsule or a cylinder.
//!
//! Why: parry's GJK drops a new support point that lies within an absolute tolerance of
//! its simplex (`|ab × ac|² < 10 ε`, not scaled to the shapes) and stops at a relative
//! gap of √(10 ε) ≈ 1.5e-7; on a curved configuration space obstacle it then reports
//! its upper bound, which over-estimated clearances by up to ~20 µm (the unsafe way).
//! Here a capsule is its segment ⊕ a ball: its radius comes off the segment's signed
//! distance, exactly, penetrating or not (the penetration depths of convex shapes add
//! as their Minkowski sums do). Two segments have a closed form; every other pair runs
//! a GJK of its own that stops only when its certified lower bound on the distance is
//! within [`GAP_ABS`] + [`GAP_REL`] × distance of the distance it reports. Cores that
//! overlap (the segment or cylinder itself penetrating) take parry's EPA depth.

use super::convert::{from_vec, to_pose};
use crate::control::Proximity;
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use rapier3d_f64::math::Vector;
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Shape, ShapeType};

/// Absolute part of the gap [m] between GJK's certified lower bound and its reported
/// distance at which it stops: a thousand times under the 1e-9 m the distances are
/// held to, a thousand times over the rounding of metre-sized coordinates.
const GAP_ABS: f64 = 1e-12;

/// Relative part of that gap (× the distance): keeps the stop reachable in rounding
/// for far shapes (up to [`crate::control::FAR`] = 100 m).
const GAP_REL: f64 = 1e-13;

/// GJK iterations before it gives up on closing the gap (it reports what it has): a
/// segment against a box closes it in about three, curved pairs in ten to twenty (at
/// most 39 on the tests' random placements).
const MAX_ITERATIONS: usize = 64;

/// parry's `contact` query on two shapes placed in the world: signed distance [m]
/// (valid also when penetrating), witness points on each surface (world), the unit
/// normal from shape 2 toward shape 1; `None` beyond `max_distance` [m].
pub(super) fn parry_contact(
    pose1: &Isometry3<f64>,
    s1: &dyn Shape,
    pose2: &Isometry3<f64>,
    s2: &dyn Shape,
    max_distance: f64,
) -> Option<Proximity> {
    let c = query::contact(&to_pose(pose1), s1, &to_pose(pose2), s2, max_distance).ok()??;
    Some(Proximity {
        distance: c.dist,
        point1: Point3::from(from_vec(c.point1)),
        point2: Point3::from(from_vec(c.point2)),
        normal: -from_vec(c.normal1),
    })
}

/// Whether the pair needs [`exact_proximity`]: a capsule or a cylinder against a
/// cuboid, a hull, a capsule or a cylinder. Pairs with a ball are exact in parry (a
/// closed-form point projection), polytope pairs too (GJK ends on the exact face).
pub(super) fn needs_exact(s1: &dyn Shape, s2: &dyn Shape) -> bool {
    let curved = |s: &dyn Shape| matches!(s.shape_type(), ShapeType::Capsule | ShapeType::Cylinder);
    let convex = |s: &dyn Shape| {
        matches!(
            s.shape_type(),
            ShapeType::Capsule
                | ShapeType::Cylinder
                | ShapeType::Cuboid
                | ShapeType::ConvexPolyhedron
        )
    };
    (curved(s1) || curved(s2)) && convex(s1) && convex(s2)
}

/// The signed distance of a [`needs_exact`] pair, with [`parry_contact`]'s contract:
/// distance [m] (negative when penetrating), witness points on each surface (world),
/// unit normal from shape 2 toward shape 1; `None` beyond `max_distance` [m]. Separated
/// cores are within [`GAP_ABS`] + [`GAP_REL`] × distance of the exact distance;
/// overlapping cores carry parry's EPA depth. Other pairs go to parry unchanged.
pub(super) fn exact_proximity(
    pose1: &Isometry3<f64>,
    s1: &dyn Shape,
    pose2: &Isometry3<f64>,
    s2: &dyn Shape,
    max_distance: f64,
) -> Option<Proximity> {
    let (Some(c1), Some(c2)) = (Swept::new(pose1, s1), Swept::new(pose2, s2)) else {
        return parry_contact(pose1, s1, pose2, s2, max_distance);
    };
    let radii = c1.radius + c2.radius;
    let [a1, b1] = c1.axis;
    let [a2, b2] = c2.axis;
    let centres = nalgebra::center(&a1, &b1) - nalgebra::center(&a2, &b2);
    // The axes' closest points: the exact answer for two segments, else GJK's first
    // direction (for the long shapes here near the final one: fewer iterations).
    let axes = segment_segment(&a1, &b1, &a2, &b2, &centres);
    let core = match (&c1.core, &c2.core) {
        (Core::Segment(..), Core::Segment(..)) => Some(axes),
        (k1, k2) => match gjk(k1, k2, &axes.normal, max_distance + radii) {
            Gjk::Apart(p) => Some(p),
            Gjk::Far => None,
            // The origin enclosed in support points, or on the simplex: the cores
            // overlap or touch, whatever sign parry's own, looser GJK gives a graze.
            Gjk::Overlap => parry_contact(pose1, c1.shape, pose2, c2.shape, max_distance + radii)
                .map(|p| Proximity {
                    distance: p.distance.min(0.0),
                    ..p
                }),
            Gjk::Unresolved => {
                parry_contact(pose1, c1.shape, pose2, c2.shape, max_distance + radii)
            }
        },
    }?;
    let p = Proximity {
        distance: core.distance - radii,
        point1: core.point1 - core.normal * c1.radius,
        point2: core.point2 + core.normal * c2.radius,
        normal: core.normal,
    };
    (p.distance <= max_distance).then_some(p)
}

/// A shape placed in the world as its core and the radius of the ball swept around the
/// core: a capsule is its segment and radius, a cylinder, cuboid or hull itself and 0.
struct Swept<'a> {
    /// The core, placed (world).
    core: Core<'a>,
    /// The core as a parry shape at its pose, for the overlap fallback.
    shape: &'a dyn Shape,
    /// The swept ball's radius [m].
    radius: f64,
    /// A segment inside the core (world) [m]: a segment's or cylinder's axis, a box's or
    /// hull's centre twice. GJK's first direction joins the closest points of two.
    axis: [Point3<f64>; 2],
}

/// The convex cores GJK runs on, placed in the world.
enum Core<'a> {
    /// A segment between two points (world) [m].
    Segment(Point3<f64>, Point3<f64>),
    /// A box of half extents [m] about its frame.
    Cuboid(Frame, Vector3<f64>),
    /// parry's cylinder about its frame's y axis: half height, radius [m].
    Cylinder(Frame, f64, f64),
    /// A convex hull of points in its frame [m].
    Hull(Frame, &'a [Vector]),
}

/// A shape's pose as a rotation matrix and a translation [m]: each support point turns
/// a direction in and a point out, cheaper with the matrix than with the quaternion.
#[derive(Clone, Copy)]
struct Frame {
    rotation: Matrix3<f64>,
    translation: Vector3<f64>,
}

impl Frame {
    fn new(pose: &Isometry3<f64>) -> Self {
        Frame {
            rotation: pose.rotation.to_rotation_matrix().into_inner(),
            translation: pose.translation.vector,
        }
    }

    /// A world direction in the shape's frame.
    fn local(&self, d: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(d)
    }

    /// A point of the shape's frame in the world [m].
    fn world(&self, p: &Vector3<f64>) -> Point3<f64> {
        Point3::from(self.rotation * p + self.translation)
    }
}

impl<'a> Swept<'a> {
    /// The core of `s` at `pose`, or `None` for a shape that is none of the four kinds.
    fn new(pose: &Isometry3<f64>, s: &'a dyn Shape) -> Option<Self> {
        if let Some(c) = s.as_capsule() {
            let (a, b) = (
                pose * Point3::from(from_vec(c.segment.a)),
                pose * Point3::from(from_vec(c.segment.b)),
            );
            return Some(Swept {
                core: Core::Segment(a, b),
                shape: &c.segment,
                radius: c.radius,
                axis: [a, b],
            });
        }
        let frame = Frame::new(pose);
        let core = if let Some(c) = s.as_cylinder() {
            Core::Cylinder(frame, c.half_height, c.radius)
        } else if let Some(c) = s.as_cuboid() {
            Core::Cuboid(frame, from_vec(c.half_extents))
        } else if let Some(h) = s.as_convex_polyhedron() {
            Core::Hull(frame, h.points())
        } else {
            return None;
        };
        let axis = match core {
            Core::Cylinder(f, half_height, _) => [
                f.world(&Vector3::new(0.0, -half_height, 0.0)),
                f.world(&Vector3::new(0.0, half_height, 0.0)),
            ],
            Core::Hull(f, points) => {
                let sum = points.iter().fold(Vector::ZERO, |acc, p| acc + *p);
                let c = f.world(&from_vec(sum / points.len().max(1) as f64));
                [c, c]
            }
            _ => [Point3::from(pose.translation.vector); 2],
        };
        Some(Swept {
            core,
            shape: s,
            radius: 0.0,
            axis,
        })
    }
}

impl Core<'_> {
    /// A point of the core farthest along `d` (world; any length) [m]: exact, in
    /// closed form for the segment, box and cylinder, over the vertices for a hull.
    fn support(&self, d: &Vector3<f64>) -> Point3<f64> {
        match *self {
            Core::Segment(a, b) => {
                if d.dot(&(b - a)) > 0.0 {
                    b
                } else {
                    a
                }
            }
            Core::Cuboid(ref f, h) => {
                let l = f.local(d);
                f.world(&Vector3::new(
                    h.x.copysign(l.x),
                    h.y.copysign(l.y),
                    h.z.copysign(l.z),
                ))
            }
            Core::Cylinder(ref f, half_height, radius) => {
                let l = f.local(d);
                let n = (l.x * l.x + l.z * l.z).sqrt();
                let (x, z) = if n > 0.0 {
                    (radius * l.x / n, radius * l.z / n)
                } else {
                    (0.0, 0.0)
                };
                f.world(&Vector3::new(x, half_height.copysign(l.y), z))
            }
            Core::Hull(ref f, points) => {
                let l = f.local(d);
                let mut best = (f64::NEG_INFINITY, Vector::ZERO);
                for p in points {
                    let dot = p.x * l.x + p.y * l.y + p.z * l.z;
                    if dot > best.0 {
                        best = (dot, *p);
                    }
                }
                f.world(&from_vec(best.1))
            }
        }
    }
}

/// A point of the configuration space obstacle A − B: `w = a − b` with its two
/// support points (world) [m].
#[derive(Clone, Copy)]
struct CsoPoint {
    w: Vector3<f64>,
    a: Point3<f64>,
    b: Point3<f64>,
}

/// GJK's answer on two cores.
enum Gjk {
    /// Apart (or touching within the gap): the core distance [m], the closest points,
    /// the unit normal from B toward A.
    Apart(Proximity),
    /// Certified farther than the cutoff.
    Far,
    /// The origin enclosed by support points or on the simplex: the cores overlap or
    /// touch (within 1e-15 m).
    Overlap,
    /// Neither a separation certified nor the origin enclosed (GJK stalled in
    /// rounding, or ran out of iterations, with its lower bound still ≤ 0).
    Unresolved,
}

/// Distance between cores `a` and `b` by GJK (Gilbert, Johnson & Keerthi 1988) on
/// A − B, from direction `init` (world, from B toward A). Each step's support point
/// gives a certified lower bound `v̂·w` on the distance (the plane through it
/// bounds A − B), the simplex's closest point `v` an upper one, `|v|`; it stops when
/// they meet within the gap, or when the lower bound passes `cutoff` [m].
fn gjk(a: &Core, b: &Core, init: &Vector3<f64>, cutoff: f64) -> Gjk {
    let support = |v: &Vector3<f64>| {
        let (pa, pb) = (a.support(&-v), b.support(v));
        CsoPoint {
            w: pa - pb,
            a: pa,
            b: pb,
        }
    };
    let init = if init.norm_squared() > 0.0 {
        *init
    } else {
        Vector3::x()
    };
    let mut simplex = [support(&init); 4];
    let mut weights = [1.0, 0.0, 0.0, 0.0];
    let mut len = 1;
    let mut v = simplex[0].w;
    let mut lower = f64::NEG_INFINITY;
    for _ in 0..MAX_ITERATIONS {
        let vn = v.norm();
        if vn <= 1e-15 {
            return Gjk::Overlap;
        }
        let next = support(&v);
        lower = lower.max(v.dot(&next.w) / vn);
        if lower > cutoff {
            return Gjk::Far;
        }
        if vn - lower <= GAP_ABS + GAP_REL * vn {
            break;
        }
        let count = len + 1;
        let mut trial = simplex;
        trial[len] = next;
        let points: [Vector3<f64>; 4] = std::array::from_fn(|i| trial[i].w);
        let Some(lambda) = closest_in_hull(&points[..count]) else {
            return Gjk::Overlap;
        };
        let nv: Vector3<f64> = (0..count).map(|i| trial[i].w * lambda[i]).sum();
        if nv.norm() >= vn {
            // No progress in rounding: keep the last simplex and its bounds.
            break;
        }
        len = 0;
        for (c, &l) in trial[..count].iter().zip(&lambda) {
            if l > 0.0 {
                simplex[len] = *c;
                weights[len] = l;
                len += 1;
            }
        }
        v = nv;
    }
    if lower <= 0.0 && v.norm() > GAP_ABS {
        return Gjk::Unresolved;
    }
    let (mut pa, mut pb) = (Vector3::zeros(), Vector3::zeros());
    for i in 0..len {
        pa += simplex[i].a.coords * weights[i];
        pb += simplex[i].b.coords * weights[i];
    }
    let (pa, pb) = (Point3::from(pa), Point3::from(pb));
    let d = pa - pb;
    let distance = d.norm();
    if distance <= 1e-15 {
        return Gjk::Overlap;
    }
    Gjk::Apart(Proximity {
        distance,
        point1: pa,
        point2: pb,
        normal: d / distance,
    })
}

/// Barycentric weights (≥ 0, summing to 1) of the point of the convex hull of `w` (one
/// to four points, the last one new) closest to the origin; `None` when four points
/// enclose the origin. The affine projection of the origin on every subset holding the
/// new point is tried (the old simplex's best is the point GJK just left: a step that
/// does not beat it is caught as a stall) and the feasible one nearest the origin kept.
/// GJK recombines the points with these weights, so rounding in a thin subset can only
/// lose optimality (another subset wins), never report a point outside the hull.
fn closest_in_hull(w: &[Vector3<f64>]) -> Option<[f64; 4]> {
    let n = w.len();
    let newest = n - 1;
    if n == 4
        && let Some((l, _)) = affine_projection(w, &[0, 1, 2, 3])
        && l.iter().all(|&x| x >= 0.0)
    {
        // The origin inside the tetrahedron (its weights are its coordinates), unless
        // rounding in a flat one made them up: their combination must be the origin.
        let v: Vector3<f64> = w.iter().zip(&l).map(|(p, x)| p * *x).sum();
        let scale = w.iter().map(|p| p.norm()).fold(0.0, f64::max);
        if v.norm() <= 1e-12 * scale.max(1.0) {
            return None;
        }
    }
    let mut best: Option<([f64; 4], f64)> = None;
    // the subsets of the older points, each with the new one
    for others in 0u32..(1 << newest) {
        let mut idx = [0usize; 4];
        let mut k = 0;
        for i in 0..newest {
            if others & (1 << i) != 0 {
                idx[k] = i;
                k += 1;
            }
        }
        idx[k] = newest;
        k += 1;
        if k == 4 {
            continue;
        }
        let Some((mu, d2)) = affine_projection(w, &idx[..k]) else {
            continue;
        };
        if mu[..k].iter().any(|&m| m < 0.0) || best.is_some_and(|(_, b)| d2 >= b) {
            continue;
        }
        let mut lambda = [0.0; 4];
        for (j, &i) in idx[..k].iter().enumerate() {
            lambda[i] = mu[j];
        }
        best = Some((lambda, d2));
    }
    best.map(|(l, _)| l)
}

/// Barycentric coordinates (in `idx` order) of the origin's projection on the affine
/// hull of the points `w[idx]` (one to four), and its squared distance from the origin
/// [m²] (0 for four points); `None` for a degenerate subset.
fn affine_projection(w: &[Vector3<f64>], idx: &[usize]) -> Option<([f64; 4], f64)> {
    let p0 = w[idx[0]];
    let mut out = [0.0; 4];
    let d2 = match idx.len() {
        1 => {
            out[0] = 1.0;
            p0.norm_squared()
        }
        2 => {
            let e = w[idx[1]] - p0;
            let g = e.norm_squared();
            if g <= 0.0 {
                return None;
            }
            let m = -e.dot(&p0) / g;
            out[0] = 1.0 - m;
            out[1] = m;
            (p0 + e * m).norm_squared()
        }
        3 => {
            // From an end of the shortest edge, so that on a thin triangle (two support
            // points close together, one far off) the normal keeps its precision; the
            // foot of the origin on the plane, then its coordinates along the edges.
            let len = |a: usize, b: usize| (w[idx[a]] - w[idx[b]]).norm_squared();
            let (l01, l12, l20) = (len(0, 1), len(1, 2), len(2, 0));
            let (o, s, l) = if l01 <= l12 && l01 <= l20 {
                (0, 1, 2)
            } else if l12 <= l20 {
                (1, 2, 0)
            } else {
                (2, 0, 1)
            };
            let p0 = w[idx[o]];
            let (e1, e2) = (w[idx[s]] - p0, w[idx[l]] - p0);
            let n = e1.cross(&e2);
            let nn = n.norm_squared();
            if nn <= 0.0 {
                return None;
            }
            let h = n.dot(&p0) / nn;
            let d = n * h - p0;
            let m1 = d.cross(&e2).dot(&n) / nn;
            let m2 = e1.cross(&d).dot(&n) / nn;
            out[o] = 1.0 - m1 - m2;
            out[s] = m1;
            out[l] = m2;
            h * h * nn
        }
        _ => {
            // In 3-D the affine hull of four points is everything: the origin's own
            // barycentric coordinates, by Cramer's rule.
            let e = [w[idx[1]] - p0, w[idx[2]] - p0, w[idx[3]] - p0];
            let det = e[0].dot(&e[1].cross(&e[2]));
            if det == 0.0 {
                return None;
            }
            let m1 = -p0.dot(&e[1].cross(&e[2])) / det;
            let m2 = -e[0].dot(&p0.cross(&e[2])) / det;
            let m3 = -e[0].dot(&e[1].cross(&p0)) / det;
            out = [1.0 - m1 - m2 - m3, m1, m2, m3];
            0.0
        }
    };
    (out.iter().all(|x| x.is_finite()) && d2.is_finite()).then_some((out, d2))
}

/// Closest points of segments `a1b1` and `a2b2` (world) [m], in closed form (Ericson,
/// *Real-Time Collision Detection* §5.1.9), checked against the four endpoint
/// projections so nearly parallel segments keep their exact distance. When the
/// segments cross, the normal is their common perpendicular, turned toward
/// `towards1` (from shape 2 toward shape 1).
fn segment_segment(
    a1: &Point3<f64>,
    b1: &Point3<f64>,
    a2: &Point3<f64>,
    b2: &Point3<f64>,
    towards1: &Vector3<f64>,
) -> Proximity {
    let (d1, d2, r) = (b1 - a1, b2 - a2, a1 - a2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let clamp = |x: f64| x.clamp(0.0, 1.0);
    let (s, t) = if a <= 0.0 && e <= 0.0 {
        (0.0, 0.0)
    } else if a <= 0.0 {
        (0.0, clamp(f / e))
    } else {
        let c = d1.dot(&r);
        if e <= 0.0 {
            (clamp(-c / a), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let s = if denom > 0.0 {
                clamp((b * f - c * e) / denom)
            } else {
                0.0
            };
            let t = (b * s + f) / e;
            if t < 0.0 {
                (clamp(-c / a), 0.0)
            } else if t > 1.0 {
                (clamp((b - c) / a), 1.0)
            } else {
                (s, t)
            }
        }
    };
    let on = |p: &Point3<f64>, q: &Point3<f64>, x: &Point3<f64>| {
        let d = q - p;
        let l = d.norm_squared();
        if l > 0.0 {
            p + d * clamp((x - p).dot(&d) / l)
        } else {
            *p
        }
    };
    let mut best = (a1 + d1 * s, a2 + d2 * t);
    for (p1, p2) in [
        (*a1, on(a2, b2, a1)),
        (*b1, on(a2, b2, b1)),
        (on(a1, b1, a2), *a2),
        (on(a1, b1, b2), *b2),
    ] {
        if (p1 - p2).norm_squared() < (best.0 - best.1).norm_squared() {
            best = (p1, p2);
        }
    }
    let (p1, p2) = best;
    let distance = (p1 - p2).norm();
    let normal = if distance > 0.0 {
        (p1 - p2) / distance
    } else {
        // Crossing (or touching end to end): their common perpendicular, else (parallel)
        // one of the axis, else (two points) the line of the centres.
        let axis = if a > 0.0 { d1 } else { d2 };
        let n = [
            d1.cross(&d2),
            axis.cross(&least_aligned_axis(&axis)),
            *towards1,
        ]
        .into_iter()
        .find(|n| n.norm_squared() > 0.0)
        .map_or(Vector3::x(), |n| n.normalize());
        if n.dot(towards1) < 0.0 { -n } else { n }
    };
    Proximity {
        distance,
        point1: p1,
        point2: p2,
        normal,
    }
}

/// The coordinate axis least aligned with `v`: crossed with a non-zero `v`, never zero.
fn least_aligned_axis(v: &Vector3<f64>) -> Vector3<f64> {
    let a = v.abs();
    if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    }
}
