//! Regression for the outside check (Pinocchio + coal): parry's capsule and cylinder
//! queries against non-ball shapes over-estimated the separation by up to 19 µm.
//!
//! Each distance from [`proximity`] is held to 1e-9 m of a reference this file computes
//! on its own, never from parry or the code under test: closed forms worked out by hand
//! for simple placements, and for random ones the minimum over one shape of the closed-form
//! distance from its points to the other shape. That distance is convex in the point, so
//! nested golden-section searches over the shape's parameters (a capsule's axis, a
//! cylinder's height × disk) find its minimum to rounding (the Panda hull's triangles
//! are parry's hull: the shape itself, not a distance). Penetrations get hand-made
//! depths; random ones the minimum over directions of the overlap's width from the
//! support functions and, for a capsule whose segment stays clear, the segment's
//! distance less the radius (the two agree to 1e-9 m). Run with `--nocapture` for the
//! table of old (parry alone) and new errors.

use clearance::control::FAR;
use clearance::physics::{convexify_meshes, proximity};
use clearance::robot::{Geometry, Robot};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::math::Vector;
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};
use std::f64::consts::{FRAC_PI_2, PI};

/// The target: distances within this of an exact reference [m].
const TOL: f64 = 1e-9;

/// Depths of overlapping cores (a cylinder, or a capsule's segment, penetrating) are
/// parry's EPA's, held to this of the reference [m] (they come within ~3e-10).
const PEN_TOL: f64 = 1e-6;

/// A convex solid placed in the world, with what the reference needs of it.
#[derive(Clone)]
enum Solid {
    /// Centre and radius [m].
    Ball(Isometry3<f64>, f64),
    /// Half extents [m] about the pose.
    Box(Isometry3<f64>, Vector3<f64>),
    /// Along the pose's z axis: half length of the segment, radius [m].
    Capsule(Isometry3<f64>, f64, f64),
    /// Along the pose's z axis: half length, radius [m] (built as parry's y-axis
    /// cylinder turned onto z, as the scene builds URDF cylinders).
    Cylinder(Isometry3<f64>, f64, f64),
    /// A convex hull: its points and boundary triangles in the pose's frame [m].
    Hull(Isometry3<f64>, Vec<Point3<f64>>, Vec<[u32; 3]>),
}

impl Solid {
    fn pose(&self) -> &Isometry3<f64> {
        match self {
            Solid::Ball(p, _)
            | Solid::Box(p, _)
            | Solid::Capsule(p, ..)
            | Solid::Cylinder(p, ..)
            | Solid::Hull(p, ..) => p,
        }
    }

    fn placed(&self, pose: Isometry3<f64>) -> Solid {
        let mut s = self.clone();
        match &mut s {
            Solid::Ball(p, _)
            | Solid::Box(p, _)
            | Solid::Capsule(p, ..)
            | Solid::Cylinder(p, ..)
            | Solid::Hull(p, ..) => *p = pose,
        }
        s
    }

    fn kind(&self) -> &'static str {
        match self {
            Solid::Ball(..) => "ball",
            Solid::Box(..) => "cuboid",
            Solid::Capsule(..) => "capsule",
            Solid::Cylinder(..) => "cylinder",
            Solid::Hull(..) => "hull",
        }
    }

    /// The parry shape and the pose [`proximity`] takes it at.
    fn parry(&self) -> (Isometry3<f64>, SharedShape) {
        let v = |v: &Vector3<f64>| Vector::new(v.x, v.y, v.z);
        match self {
            Solid::Ball(p, r) => (*p, SharedShape::new(Ball::new(*r))),
            Solid::Box(p, h) => (*p, SharedShape::new(Cuboid::new(v(h)))),
            Solid::Capsule(p, hl, r) => (*p, SharedShape::new(Capsule::new_z(*hl, *r))),
            Solid::Cylinder(p, hl, r) => (
                p * Isometry3::rotation(Vector3::x() * FRAC_PI_2),
                SharedShape::new(Cylinder::new(*hl, *r)),
            ),
            Solid::Hull(p, points, _) => {
                let pts: Vec<Vector> = points.iter().map(|q| v(&q.coords)).collect();
                (*p, SharedShape::convex_hull(&pts).unwrap())
            }
        }
    }

    /// Distance [m] from world point `q` to the solid (0 inside), in closed form in the
    /// solid's frame.
    fn distance_to(&self, q: &Point3<f64>) -> f64 {
        let l = self.pose().inverse_transform_point(q);
        match self {
            Solid::Ball(_, r) => (l.coords.norm() - r).max(0.0),
            Solid::Box(_, h) => {
                let c = Vector3::new(
                    (l.x.abs() - h.x).max(0.0),
                    (l.y.abs() - h.y).max(0.0),
                    (l.z.abs() - h.z).max(0.0),
                );
                c.norm()
            }
            Solid::Capsule(_, hl, r) => {
                let z = l.z.clamp(-hl, *hl);
                ((l - Point3::new(0.0, 0.0, z)).norm() - r).max(0.0)
            }
            Solid::Cylinder(_, hl, r) => {
                let radial = (l.x.hypot(l.y) - r).max(0.0);
                let axial = (l.z.abs() - hl).max(0.0);
                radial.hypot(axial)
            }
            Solid::Hull(_, points, tris) => {
                if hull_contains(points, tris, &l) {
                    return 0.0;
                }
                tris.iter()
                    .map(|t| {
                        let [a, b, c] = t.map(|i| points[i as usize]);
                        (l - closest_on_triangle(&l, &a, &b, &c)).norm()
                    })
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// The support function h(n) = max over the solid of n·x [m], in closed form.
    fn support(&self, n: &Vector3<f64>) -> f64 {
        let p = self.pose();
        let l = p.rotation.inverse_transform_vector(n);
        let c = n.dot(&p.translation.vector);
        c + match self {
            Solid::Ball(_, r) => r * l.norm(),
            Solid::Box(_, h) => l.x.abs() * h.x + l.y.abs() * h.y + l.z.abs() * h.z,
            Solid::Capsule(_, hl, r) => l.z.abs() * hl + r * l.norm(),
            Solid::Cylinder(_, hl, r) => l.z.abs() * hl + r * l.x.hypot(l.y),
            Solid::Hull(_, points, _) => points
                .iter()
                .map(|q| q.coords.dot(&l))
                .fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// The minimum over this solid's points of `f`, a convex function [m]: nested
    /// golden-section searches (the minimum over some coordinates of a convex function
    /// on a convex set is convex in the rest).
    fn minimum_of(&self, f: &dyn Fn(&Point3<f64>) -> f64) -> f64 {
        let p = *self.pose();
        match self {
            Solid::Ball(_, r) => {
                // a ball: its centre's distance minus its radius (for distances only)
                f(&Point3::from(p.translation.vector)) - r
            }
            Solid::Capsule(_, hl, r) => {
                golden(-hl, *hl, &|z| f(&(p * Point3::new(0.0, 0.0, z)))) - r
            }
            Solid::Box(_, h) => golden(-h.x, h.x, &|x| {
                golden(-h.y, h.y, &|y| {
                    golden(-h.z, h.z, &|z| f(&(p * Point3::new(x, y, z))))
                })
            }),
            Solid::Cylinder(_, hl, r) => golden(-hl, *hl, &|z| {
                golden(-r, *r, &|x| {
                    let w = (r * r - x * x).max(0.0).sqrt();
                    golden(-w, w, &|y| f(&(p * Point3::new(x, y, z))))
                })
            }),
            Solid::Hull(..) => unreachable!("hulls are only ever the second solid"),
        }
    }
}

/// The minimum of a convex function on [lo, hi] by golden-section search (60 steps:
/// the bracket shrinks by 0.618⁶⁰ ≈ 3e-13, to under 1e-13 m on these shapes).
fn golden(lo: f64, hi: f64, f: &dyn Fn(f64) -> f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    let mut best = f(lo).min(f(hi)).min(fc).min(fd);
    for _ in 0..60 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
            best = best.min(fc);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
            best = best.min(fd);
        }
    }
    best
}

/// Closest point to `p` on triangle abc (Ericson, Real-Time Collision Detection §5.1.5).
fn closest_on_triangle(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> Point3<f64> {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Whether `p` is inside the closed hull: behind every triangle's plane (the triangles of
/// a convex hull, wound either way: the centroid decides the side).
fn hull_contains(points: &[Point3<f64>], tris: &[[u32; 3]], p: &Point3<f64>) -> bool {
    let centroid = points.iter().map(|q| q.coords).sum::<Vector3<f64>>() / points.len() as f64;
    tris.iter().all(|t| {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let n = (b - a).cross(&(c - a));
        let inward = n.dot(&(centroid - a.coords)).signum();
        n.dot(&(p - a)) * inward >= 0.0
    })
}

/// Reference distance [m] between separated solids: the minimum over `a` of the
/// distance to `b` (0 when they overlap).
fn reference(a: &Solid, b: &Solid) -> f64 {
    a.minimum_of(&|q| b.distance_to(q))
}

/// Reference penetration depth [m] of overlapping solids: the minimum over unit n of
/// the width of their overlap along n, h_a(n) + h_b(−n) (the distance from the origin to
/// the boundary of the Minkowski difference). The widths are smooth off a few great
/// circles (a box's three coordinate planes, a capsule's or cylinder's plane normal to
/// its axis) and two points (a cylinder's axis), so the minimum is a local one of a
/// smooth piece: at a crossing of two circles, along a circle (720 samples, golden
/// section around each dip), or inside a region (4000 directions, a shrinking pattern
/// search from the best eight). `upper` only: a hull has kinks everywhere, and the
/// search then gives an upper bound (every width is one).
fn reference_depth(a: &Solid, b: &Solid) -> (f64, bool) {
    let width = |n: &Vector3<f64>| {
        let n = n.normalize();
        a.support(&n) + b.support(&-n)
    };
    let mut circles = Vec::new();
    let mut points = Vec::new();
    let mut exact = true;
    for s in [a, b] {
        let r = s.pose().rotation;
        match s {
            Solid::Ball(..) => {}
            Solid::Box(..) => {
                circles.extend([r * Vector3::x(), r * Vector3::y(), r * Vector3::z()])
            }
            Solid::Capsule(..) => circles.push(r * Vector3::z()),
            Solid::Cylinder(..) => {
                circles.push(r * Vector3::z());
                points.extend([r * Vector3::z(), -(r * Vector3::z())]);
            }
            Solid::Hull(..) => exact = false,
        }
    }
    for (i, m) in circles.iter().enumerate() {
        for k in &circles[i + 1..] {
            let c = m.cross(k);
            if c.norm() > 1e-9 {
                points.extend([c, -c]);
            }
        }
    }
    let mut best = points.iter().map(&width).fold(f64::INFINITY, f64::min);
    for m in &circles {
        let (t1, t2) = tangents(m);
        let on = |th: f64| width(&(t1 * th.cos() + t2 * th.sin()));
        let n = 720;
        let step = 2.0 * PI / n as f64;
        let f: Vec<f64> = (0..n).map(|k| on(k as f64 * step)).collect();
        for k in 0..n {
            if f[k] <= f[(k + n - 1) % n] && f[k] <= f[(k + 1) % n] {
                let th = k as f64 * step;
                best = best.min(golden(th - step, th + step, &on));
            }
        }
    }
    let count = 4000;
    let mut starts: Vec<(f64, Vector3<f64>)> = (0..count)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
            let phi = PI * (3.0 - 5f64.sqrt()) * i as f64;
            let s = (1.0 - z * z).sqrt();
            let n = Vector3::new(s * phi.cos(), s * phi.sin(), z);
            (width(&n), n)
        })
        .collect();
    starts.sort_by(|x, y| x.0.total_cmp(&y.0));
    for &(mut w, mut n) in starts.iter().take(8) {
        let (mut step, mut moves) = (0.05, 0);
        while step > 1e-13 {
            let (t1, t2) = tangents(&n);
            let mut moved = false;
            for d in [t1, -t1, t2, -t2, t1 + t2, -t1 - t2, t1 - t2, t2 - t1] {
                let m = (n + d * step).normalize();
                let wm = width(&m);
                if wm < w {
                    (w, n, moved) = (wm, m, true);
                }
            }
            // (a valley along a kink would take tiny steps for ever: the circles have it)
            moves += 1;
            if !moved || moves > 40 {
                (step, moves) = (step * 0.5, 0);
            }
        }
        best = best.min(w);
    }
    (best, exact)
}

fn tangents(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let t = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = n.cross(&t).normalize();
    (t1, n.cross(&t1))
}

/// [`proximity`] of two solids, and parry's own `contact` distance on the same shapes.
fn measure(a: &Solid, b: &Solid) -> (clearance::control::Proximity, f64) {
    let ((pa, sa), (pb, sb)) = (a.parry(), b.parry());
    let p = proximity(&pa, &sa, &pb, &sb, FAR).expect("within FAR");
    let iso = |i: &Isometry3<f64>| {
        let q = i.rotation.quaternion();
        rapier3d_f64::math::Pose::from_parts(
            Vector::new(i.translation.x, i.translation.y, i.translation.z),
            rapier3d_f64::math::Rotation::from_xyzw(q.i, q.j, q.k, q.w),
        )
    };
    let old = query::contact(&iso(&pa), sa.as_ref(), &iso(&pb), sb.as_ref(), FAR)
        .unwrap()
        .unwrap()
        .dist;
    (p, old)
}

/// The contract of a separated pair, checked with this file's closed forms: the
/// distance within [`TOL`] of `want`, each witness on its own solid's surface and at
/// the distance from the other solid, the normal the unit vector from point 2 to
/// point 1, and the same with the shapes swapped. Returns the error.
fn check_apart(a: &Solid, b: &Solid, want: f64, what: &str) -> f64 {
    let (p, _) = measure(a, b);
    let err = (p.distance - want).abs();
    assert!(
        err <= TOL,
        "{what}: {} – {}: got {:.15}, reference {want:.15} (error {err:.2e})",
        a.kind(),
        b.kind(),
        p.distance
    );
    assert!(
        a.distance_to(&p.point1) <= TOL,
        "{what}: point 1 off shape 1"
    );
    assert!(
        b.distance_to(&p.point2) <= TOL,
        "{what}: point 2 off shape 2"
    );
    assert!(
        (b.distance_to(&p.point1) - want).abs() <= 2.0 * TOL
            && (a.distance_to(&p.point2) - want).abs() <= 2.0 * TOL,
        "{what}: witnesses not at the distance"
    );
    if want > 1e-6 {
        let n = (p.point1 - p.point2) / want;
        assert!(
            (p.normal - n).norm() <= 1e-6,
            "{what}: normal {:?}",
            p.normal
        );
    }
    let (q, _) = measure(b, a);
    assert!(
        (q.distance - want).abs() <= TOL,
        "{what}, swapped: got {:.15}",
        q.distance
    );
    assert!(
        want <= 1e-6 || (q.normal + p.normal).norm() <= 1e-6,
        "{what}: normals not opposite"
    );
    err
}

/// A random rotation.
fn rotation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let axis = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    UnitQuaternion::from_scaled_axis(axis.normalize() * rng.random_range(0.0..PI))
}

/// A random placement of the whole scene: distances do not change under it.
fn frame(rng: &mut ChaCha8Rng) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ),
        rotation(rng),
    )
}

/// A placement turned by `rot` and moved to `x, y, z`.
fn turned(rot: UnitQuaternion<f64>, x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), rot)
}

/// A rotation taking z onto `to`.
fn z_onto(to: Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), &to).unwrap()
}

/// Hand-made placements with their signed distances worked out on paper: `(shape 1,
/// shape 2, signed distance [m], what)`. `gap` is the separation built in (negative:
/// the penetration depth, for placements where the shallowest way out is plain).
fn hand_made(gap: f64) -> Vec<(Solid, Solid, f64, String)> {
    let slab = Solid::Box(Isometry3::identity(), Vector3::new(0.2, 0.3, 0.1));
    let mut out = Vec::new();
    let mut case = |a: Solid, b: Solid, want: f64, what: &str| {
        out.push((a, b, want, format!("{what} (gap {gap})")));
    };
    // A capsule (r 4 cm) lying along x over the slab's top face z = 0.1: the face is
    // closest, the distance is the height of the axis less r.
    let r = 0.04;
    let along_x = z_onto(Vector3::x());
    case(
        Solid::Capsule(turned(along_x, 0.03, -0.05, 0.1 + r + gap), 0.12, r),
        slab.clone(),
        gap,
        "capsule flat on a box face",
    );
    // Tilted up 0.3 rad: its lower end ball, hl sin 0.3 below the centre, is over the face.
    let tilt = z_onto(Vector3::new(0.3f64.cos(), 0.0, 0.3f64.sin()));
    let z = 0.1 + r + gap + 0.1 * 0.3f64.sin();
    case(
        Solid::Capsule(turned(tilt, 0.0, 0.1, z), 0.1, r),
        slab.clone(),
        gap,
        "capsule tilted over a box face",
    );
    // Across the slab's edge y = 0.3, z = 0.1 (along x): the axis runs in the y–z plane
    // along (0, cos β, sin β), β = −0.7, through (0.05, 0.3, 0.1 + δ). Skew lines: their
    // distance is δ cos β, reached at x = 0.05 on the edge and 0.64 δ along the axis (in
    // the segment); the axis' normal (−sin β, cos β) points out of the slab's corner.
    let beta: f64 = -0.7;
    let delta = (r + gap) / beta.cos();
    case(
        Solid::Capsule(
            turned(
                z_onto(Vector3::new(0.0, beta.cos(), beta.sin())),
                0.05,
                0.3,
                0.1 + delta,
            ),
            0.08,
            r,
        ),
        slab.clone(),
        gap,
        "capsule across a box edge",
    );
    // Two capsules on crossed axes (along x and along y), r1 + r2 + gap apart in z, each
    // closest point inside the other's segment.
    let (r1, r2) = (0.03, 0.05);
    case(
        Solid::Capsule(turned(along_x, 0.01, 0.0, 0.0), 0.2, r1),
        Solid::Capsule(
            turned(z_onto(Vector3::y()), 0.0, 0.02, r1 + r2 + gap),
            0.15,
            r2,
        ),
        gap,
        "crossed capsules",
    );
    // A capsule parallel to a cylinder (axis z, r 5 cm), beside its side.
    case(
        Solid::Cylinder(Isometry3::identity(), 0.1, 0.05),
        Solid::Capsule(
            Isometry3::translation(0.05 + 0.02 + gap, 0.0, 0.03),
            0.08,
            0.02,
        ),
        gap,
        "capsule beside a cylinder",
    );
    // A cylinder standing on the slab, its bottom cap `gap` above the top face.
    let (hl, rc) = (0.1, 0.08);
    case(
        Solid::Cylinder(Isometry3::translation(0.0, 0.0, 0.1 + hl + gap), hl, rc),
        slab.clone(),
        gap,
        "cylinder cap on a box face",
    );
    // A cylinder lying along y on a wedge's tilted top face z = 0.06 + 0.2 x (a hull of
    // eight corners), its axis rc + gap out along the face's normal from (0, 0, 0.06).
    let wedge: Vec<Point3<f64>> = [
        [-0.3, -0.2, -0.1],
        [0.3, -0.2, -0.1],
        [0.3, 0.2, -0.1],
        [-0.3, 0.2, -0.1],
        [-0.3, -0.2, 0.0],
        [0.3, -0.2, 0.12],
        [0.3, 0.2, 0.12],
        [-0.3, 0.2, 0.0],
    ]
    .iter()
    .map(|p| Point3::new(p[0], p[1], p[2]))
    .collect();
    let tris = hull_triangles(&wedge);
    let n = Vector3::new(-0.2, 0.0, 1.0).normalize();
    let axis = Vector3::new(0.0, 0.0, 0.06) + n * (rc + gap);
    case(
        Solid::Cylinder(turned(z_onto(Vector3::y()), axis.x, axis.y, axis.z), hl, rc),
        Solid::Hull(Isometry3::identity(), wedge, tris),
        gap,
        "cylinder side on a hull face",
    );
    // Two cylinders on crossed axes (along x, r 5 cm; along y, r 6 cm), side to side.
    case(
        Solid::Cylinder(turned(along_x, 0.0, 0.0, 0.0), 0.2, 0.05),
        Solid::Cylinder(
            turned(z_onto(Vector3::y()), 0.01, -0.02, 0.05 + 0.06 + gap),
            0.15,
            0.06,
        ),
        gap,
        "crossed cylinders",
    );
    // A ball off a cylinder's top rim, along the rim's outward diagonal.
    let d = Vector3::new(1.0, 0.0, 1.0).normalize() * (0.03 + gap);
    case(
        Solid::Cylinder(Isometry3::identity(), 0.1, 0.05),
        Solid::Ball(Isometry3::translation(0.05 + d.x, 0.0, 0.1 + d.z), 0.03),
        gap,
        "ball off a cylinder rim",
    );
    out
}

/// A cylinder (axis z, r 8 cm, half length 10 cm) and a box (half extents 0.1) turned
/// so its corner (0.1, 0.1, 0.1) points straight up, the corner `dx` out from the
/// bottom rim and `dz` below it. The rim point (r, 0, −hl) is the cylinder's closest
/// point to the corner (outside radially, below the cap), and the corner is the box's
/// closest to it while the three edges leaving the corner (falling at 35.3°) turn
/// away from it: dx √2 ≤ dz. Distance hypot(dx, dz).
fn rim_to_corner(dx: f64, dz: f64) -> (Solid, Solid, f64, String) {
    let up = UnitQuaternion::rotation_between(&Vector3::new(1.0, 1.0, 1.0), &Vector3::z()).unwrap();
    let corner = up * Vector3::new(0.1, 0.1, 0.1);
    let c = Vector3::new(0.08 + dx, 0.0, -0.1 - dz) - corner;
    (
        Solid::Cylinder(Isometry3::identity(), 0.1, 0.08),
        Solid::Box(turned(up, c.x, c.y, c.z), Vector3::new(0.1, 0.1, 0.1)),
        dx.hypot(dz),
        format!("cylinder rim to a box corner ({dx}, {dz})"),
    )
}

#[test]
fn hand_made_placements_match_their_closed_forms() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut cases = Vec::new();
    for gap in [0.05, 0.003, 1e-4, 1e-7, 0.0, -0.004] {
        cases.extend(hand_made(gap));
    }
    for (dx, dz) in [(0.01, 0.05), (1e-4, 0.02), (0.02, 0.03), (0.0, 0.0)] {
        cases.push(rim_to_corner(dx, dz));
    }
    let mut worst_old: f64 = 0.0;
    for (a, b, want, what) in cases {
        // the placement as built, then moved as a whole, with the shapes both ways round
        for k in 0..3 {
            let f = if k == 0 {
                Isometry3::identity()
            } else {
                frame(&mut rng)
            };
            let (a, b) = (a.placed(f * a.pose()), b.placed(f * b.pose()));
            let (p, old) = measure(&a, &b);
            worst_old = worst_old.max((old - want).abs());
            assert!(
                (p.distance - want).abs() <= TOL,
                "{what}: got {:.15}, want {want} (parry alone {old:.15})",
                p.distance
            );
            assert!(
                a.distance_to(&p.point1) <= TOL && b.distance_to(&p.point2) <= TOL,
                "{what}: witnesses off their shapes"
            );
            let (q, _) = measure(&b, &a);
            assert!(
                (q.distance - want).abs() <= TOL,
                "{what}, swapped: got {:.15}",
                q.distance
            );
            // (touching a corner to a rim, the normal is any of a cone's)
            assert!(
                want == 0.0 || (q.normal + p.normal).norm() < 1e-6,
                "{what}: normals not opposite"
            );
        }
    }
    eprintln!("hand-made placements: worst error of parry alone {worst_old:.3e} m");
}

/// Triangles of the convex hull of `points` (brute force over triples: every triple
/// whose plane has all points on one side), for small hand-made hulls.
fn hull_triangles(points: &[Point3<f64>]) -> Vec<[u32; 3]> {
    let n = points.len();
    let mut out = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let nrm = (points[j] - points[i]).cross(&(points[k] - points[i]));
                if nrm.norm() < 1e-12 {
                    continue;
                }
                let side: Vec<f64> = points.iter().map(|p| nrm.dot(&(p - points[i]))).collect();
                if side.iter().all(|&s| s <= 1e-12) || side.iter().all(|&s| s >= -1e-12) {
                    out.push([i as u32, j as u32, k as u32]);
                }
            }
        }
    }
    out
}

/// A shape of `kind` at the origin, sized like the arms' links and the worlds'
/// obstacles (radii 2–12 cm, half lengths 0.5–25 cm, boxes 1–30 cm).
fn random_solid(kind: &str, rng: &mut ChaCha8Rng, hull: &Solid) -> Solid {
    let o = Isometry3::identity();
    let mut len = |lo: f64, hi: f64| rng.random_range(lo..hi);
    match kind {
        "ball" => Solid::Ball(o, len(0.01, 0.1)),
        "cuboid" => Solid::Box(
            o,
            Vector3::new(len(0.01, 0.3), len(0.01, 0.3), len(0.01, 0.3)),
        ),
        "capsule" => Solid::Capsule(o, len(0.005, 0.25), len(0.02, 0.12)),
        "cylinder" => Solid::Cylinder(o, len(0.01, 0.25), len(0.02, 0.12)),
        _ => hull.clone(),
    }
}

/// Bounding radius of a solid about its pose's origin [m].
fn bound(s: &Solid) -> f64 {
    match s {
        Solid::Ball(_, r) => *r,
        Solid::Box(_, h) => h.norm(),
        Solid::Capsule(_, hl, r) => hl + r,
        Solid::Cylinder(_, hl, r) => hl.hypot(*r),
        Solid::Hull(_, p, _) => p.iter().map(|q| q.coords.norm()).fold(0.0, f64::max),
    }
}

/// The Panda's link 4 hull (its collision mesh's convex hull, as the scene builds it),
/// centred on its vertices' mean.
fn panda_hull() -> Solid {
    let mut robot = Robot::from_urdf_file(
        format!("{}/robots/panda/panda.urdf", env!("CARGO_MANIFEST_DIR")),
        Some("panda_link0"),
        Some("panda_hand_tcp"),
    )
    .unwrap();
    convexify_meshes(&mut robot, false);
    let link = robot.link_index("panda_link4").unwrap();
    let Geometry::Mesh {
        ref vertices,
        ref triangles,
        ..
    } = robot.links[link].shapes[0].geometry
    else {
        panic!("the Panda's link 4 is a mesh");
    };
    let c = vertices.iter().map(|p| p.coords).sum::<Vector3<f64>>() / vertices.len() as f64;
    let points: Vec<Point3<f64>> = vertices.iter().map(|p| p - c).collect();
    Solid::Hull(Isometry3::identity(), points, triangles.to_vec())
}

/// Twelve random points' hull (its triangles by brute force), centred on their mean:
/// small enough for the cylinder's three nested searches.
fn small_hull(rng: &mut ChaCha8Rng) -> Solid {
    let points: Vec<Point3<f64>> = (0..12)
        .map(|_| {
            Point3::new(
                rng.random_range(-0.15..0.15),
                rng.random_range(-0.1..0.1),
                rng.random_range(-0.05..0.05),
            )
        })
        .collect();
    let c = points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / points.len() as f64;
    let points: Vec<Point3<f64>> = points.iter().map(|p| p - c).collect();
    let tris = hull_triangles(&points);
    Solid::Hull(Isometry3::identity(), points, tris)
}

/// One random placement of kinds `ka` and `kb`: `b` turned, in a random direction at a
/// centre distance from 0.3 to 1 times the sum of the bounding radii, plus up to 5 cm
/// (about a third overlap, many within millimetres).
fn random_pair(ka: &str, kb: &str, rng: &mut ChaCha8Rng, hull: &Solid) -> (Solid, Solid) {
    let a = random_solid(ka, rng, hull);
    let b = random_solid(kb, rng, hull);
    let reach = bound(&a) + bound(&b);
    let u = rotation(rng) * Vector3::z();
    let t = rng.random_range(0.3..1.0) * reach + rng.random_range(0.0..0.05);
    let f = frame(rng);
    let a = a.placed(f * Isometry3::from_parts(Translation3::identity(), rotation(rng)));
    let b = b.placed(f * Isometry3::from_parts(Translation3::from(u * t), rotation(rng)));
    (a, b)
}

/// Reference distance [m] of a pair, minimizing over the solid with the cheaper search:
/// a ball's centre, a capsule's axis, else the first solid.
fn pair_reference(a: &Solid, b: &Solid) -> f64 {
    match (a, b) {
        (_, Solid::Ball(..)) | (_, Solid::Capsule(..)) => reference(b, a),
        _ => reference(a, b),
    }
}

/// The pair kinds the issue names (and a cuboid as shape 1), with the number of random
/// placements of each.
const PAIRS: [(&str, &str, usize); 9] = [
    ("capsule", "cuboid", 300),
    ("capsule", "hull", 150),
    ("capsule", "capsule", 300),
    ("cylinder", "cuboid", 100),
    ("cylinder", "ball", 300),
    ("cylinder", "capsule", 300),
    ("cylinder", "cylinder", 100),
    ("cylinder", "hull", 25),
    ("cuboid", "capsule", 100),
];

/// Worst errors over a set of placements: count, parry alone, now [m].
#[derive(Default)]
struct Tally(usize, f64, f64);

impl Tally {
    fn add(&mut self, old: f64, new: f64) {
        self.0 += 1;
        self.1 = self.1.max(old);
        self.2 = self.2.max(new);
    }
}

/// A penetrating placement: the sign, and the depth against the references. Returns
/// whether the pair's cores were apart (a capsule's segment clear of the other shape),
/// with the errors of parry alone and now.
fn check_penetrating(a: &Solid, b: &Solid, what: &str) -> (bool, f64, f64) {
    let (p, old) = measure(a, b);
    let (depth, exact) = reference_depth(a, b);
    assert!(p.distance < 0.0, "{what}: {} for depth {depth}", p.distance);
    // A capsule whose segment is clear of the other (convex) shape: the signed distance
    // is the segment's distance less the radius, exact (a capsule is segment ⊕ ball).
    let segment = |s: &Solid| match s {
        Solid::Capsule(pose, hl, r) => Some((Solid::Capsule(*pose, *hl, 0.0), *r)),
        _ => None,
    };
    let clear = match (segment(a), segment(b)) {
        (Some((sa, r)), _) => Some((pair_reference(&sa, b), r)),
        (None, Some((sb, r))) => Some((pair_reference(a, &sb), r)),
        _ => None,
    };
    match clear {
        Some((d, r)) if d > 0.0 => {
            let want = d - r;
            assert!(
                !exact || (want + depth).abs() <= TOL,
                "{what}: the two references disagree: {want} and −{depth}"
            );
            let err = (p.distance - want).abs();
            assert!(err <= TOL, "{what}: {} against {want}", p.distance);
            (true, (old - want).abs(), err)
        }
        _ => {
            let err = (p.distance + depth).abs();
            if exact {
                assert!(err <= PEN_TOL, "{what}: {} for depth {depth}", p.distance);
            } else {
                // a hull's: the reference depth is an upper bound
                assert!(
                    p.distance >= -depth - TOL,
                    "{what}: {} for ≤ {depth}",
                    p.distance
                );
            }
            (false, (old + depth).abs(), err)
        }
    }
}

#[test]
fn random_placements_match_the_references() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let panda = panda_hull();
    let mut table = Vec::new();
    for (ka, kb, n) in PAIRS {
        let (mut apart, mut shallow, mut deep) =
            (Tally::default(), Tally::default(), Tally::default());
        for i in 0..n {
            let hull = if ka == "cylinder" {
                small_hull(&mut rng)
            } else {
                panda.clone()
            };
            let (a, b) = random_pair(ka, kb, &mut rng, &hull);
            let what = format!("{ka}–{kb} #{i}");
            let want = pair_reference(&a, &b);
            if want > 0.0 {
                let (_, old) = measure(&a, &b);
                apart.add((old - want).abs(), check_apart(&a, &b, want, &what));
            } else {
                let (clear, old, new) = check_penetrating(&a, &b, &what);
                if clear { &mut shallow } else { &mut deep }.add(old, new);
            }
        }
        assert!(
            apart.0 >= n / 4,
            "{ka}–{kb}: only {} separated placements",
            apart.0
        );
        table.push((format!("{ka}–{kb}"), apart, shallow, deep));
    }
    eprintln!("worst |signed distance − reference| [m]: parry alone / now");
    eprintln!(
        "{:<18} {:>29} {:>29} {:>29}",
        "pair", "separated", "penetrating, core apart", "cores overlapping (EPA)"
    );
    for (pair, a, s, d) in table {
        let cell = |t: &Tally| format!("{:>4} {:>11.2e} {:>11.2e}", t.0, t.1, t.2);
        eprintln!(
            "{pair:<18} {:>29} {:>29} {:>29}",
            cell(&a),
            cell(&s),
            cell(&d)
        );
    }
}
