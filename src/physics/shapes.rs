//! The parry shapes of a scene: each link's collision shapes placed in its frame, each
//! obstacle's shape, and bounding spheres for cheap lower bounds on distances. Both
//! engines measure on these same shapes.

use super::convert::{from_vec, to_vec};
use super::{Obstacle, ObstacleShape, POINT_RADIUS};
use crate::robot::{Geometry, LinkShape, Robot};
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::math::Vector;
use rapier3d_f64::parry::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, SharedShape};
use rapier3d_f64::parry::transformation::{
    try_convex_hull,
    vhacd::{VHACD, VHACDParameters},
};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

/// A parry shape for a URDF geometry, and the local pose that puts parry's y-axis
/// cylinders onto URDF's z axis.
pub fn link_shape(g: &Geometry) -> (SharedShape, Isometry3<f64>) {
    match *g {
        Geometry::Sphere { radius } => (SharedShape::new(Ball::new(radius)), Isometry3::identity()),
        Geometry::Box { half_extents } => (
            SharedShape::new(Cuboid::new(to_vec(&half_extents))),
            Isometry3::identity(),
        ),
        Geometry::Capsule {
            radius,
            half_length,
        } => (
            SharedShape::new(Capsule::new_z(half_length, radius)),
            Isometry3::identity(),
        ),
        Geometry::Cylinder {
            radius,
            half_length,
        } => (
            SharedShape::new(Cylinder::new(half_length, radius)),
            Isometry3::rotation(Vector3::x() * FRAC_PI_2),
        ),
        Geometry::Mesh { ref vertices, .. } => (hull(vertices), Isometry3::identity()),
    }
}

/// The convex hull of a mesh's vertices. The loader refuses meshes whose vertices span no
/// volume, so the hull exists.
fn hull(vertices: &[Point3<f64>]) -> SharedShape {
    let points: Vec<Vector> = vertices.iter().map(|p| to_vec(&p.coords)).collect();
    SharedShape::convex_hull(&points)
        .expect("a mesh the loader accepted spans a volume, so it has a convex hull")
}

/// The radius used for |OC| of eq. (5): the shape's inscribed radius about its axis
/// (sphere, capsule, cylinder: its radius; box: its smallest half extent). For a mesh,
/// the radius of the largest ball centred at its hull's centroid that fits inside the
/// hull (the centroid's distance to the nearest hull face): a capsule-like link gets its
/// capsule radius, a box-like one its smallest half extent, as the primitives do.
// Hidden from the docs (not library API): outside its module only tests/meshes.rs uses
// it.
#[doc(hidden)]
pub fn link_radius(g: &Geometry) -> f64 {
    match *g {
        Geometry::Sphere { radius }
        | Geometry::Capsule { radius, .. }
        | Geometry::Cylinder { radius, .. } => radius,
        Geometry::Box { half_extents } => half_extents.min(),
        Geometry::Mesh { ref vertices, .. } => hull(vertices)
            .as_convex_polyhedron()
            .map_or(0.0, inscribed_radius),
    }
}

/// Distance from the hull's centroid to its nearest face [m] (0 for a degenerate hull).
fn inscribed_radius(c: &ConvexPolyhedron) -> f64 {
    use rapier3d_f64::parry::shape::Shape;
    let com = c.mass_properties(1.0).local_com;
    let points = c.points();
    let mut best = f64::INFINITY;
    for f in c.faces() {
        let n = f.normal;
        // any vertex of the face lies on its plane
        let v = c.vertices_adj_to_face()[f.first_vertex_or_edge as usize];
        let d = n.dot(points[v as usize] - com).abs();
        best = best.min(d);
    }
    if best.is_finite() { best } else { 0.0 }
}

/// Most triangles a mesh may have for convex decomposition (V-HACD), whose time grows
/// with them: a closed sphere of 10 000 triangles took 3.1 s, of 50 000 24 s on the test
/// machine (the convex hull alone is bounded by [`crate::robot::MAX_MESH_VERTICES`]).
pub const MAX_DECOMPOSITION_TRIANGLES: usize = 50_000;

/// The first mesh with more triangles than [`MAX_DECOMPOSITION_TRIANGLES`]: its link,
/// its URDF filename and its triangle count. Check before [`convexify_meshes`] with
/// decomposition.
pub fn too_large_to_decompose(robot: &Robot) -> Option<(&str, &str, usize)> {
    robot.links.iter().find_map(|l| {
        l.shapes.iter().find_map(|s| match &s.geometry {
            Geometry::Mesh {
                triangles, source, ..
            } if triangles.len() > MAX_DECOMPOSITION_TRIANGLES => {
                Some((l.name.as_str(), &**source, triangles.len()))
            }
            _ => None,
        })
    })
}

/// The relative size of the joggle before a hull: see [`joggled`].
const JOGGLE: f64 = 1e-9;

/// `points`, each moved by a deterministic pseudo-random offset of at most [`JOGGLE`]
/// times their extent per axis (qhull's `QJ`): the coplanar and cocircular points of CAD
/// meshes (a cylinder's caps) are where parry's quickhull takes quadratic time and
/// memory — 8 000 points on two circles: 8.3 s, 2.2 GB; 20 000: aborted past 6 GB — and
/// in general position it takes 0.04 s and 0.15 s. The hull is that of the moved
/// points: at most 1 nm off for a 1 m link.
fn joggled(points: &[Vector]) -> Vec<Vector> {
    let (mut lo, mut hi) = (
        Vector::splat(f64::INFINITY),
        Vector::splat(f64::NEG_INFINITY),
    );
    for p in points {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let extent = (hi - lo).max_element();
    // splitmix64 of the index: the same offsets on every run and machine
    let unit = |k: u64| {
        let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let k = 3 * i as u64;
            let d = Vector::new(unit(k), unit(k + 1), unit(k + 2));
            *p + d * (2.0 * JOGGLE * extent)
        })
        .collect()
}

/// The vertices of the convex hull of `vertices` (joggled as the arm's meshes are, see
/// [`convexify_meshes`]); `None` when they span no volume.
pub fn mesh_hull(vertices: &[Point3<f64>]) -> Option<Vec<Point3<f64>>> {
    let points: Vec<Vector> = vertices.iter().map(|p| to_vec(&p.coords)).collect();
    if points.len() < 4 {
        return None;
    }
    let (v, _) = try_convex_hull(&joggled(&points)).ok()?;
    let hull: Vec<Point3<f64>> = v.iter().map(|p| Point3::from(from_vec(*p))).collect();
    let pts: Vec<Vector> = hull.iter().map(|p| to_vec(&p.coords)).collect();
    SharedShape::convex_hull(&pts).map(|_| hull)
}

/// Replaces each mesh shape of `robot` by its convex hull's vertices and triangles, or,
/// with `decompose`, by the convex parts of a V-HACD decomposition (parry's, default
/// parameters: voxel resolution 64, concavity 0.01), one [`Geometry::Mesh`] per part.
/// Collisions and distances are the same before and after without `decompose` (a mesh
/// is always collided with as its hull); this keeps only the hull's vertices, so that
/// later shape building is cheap. Decomposition time grows with the triangles: world
/// files refuse meshes past [`too_large_to_decompose`] first.
pub fn convexify_meshes(robot: &mut Robot, decompose: bool) {
    for link in &mut robot.links {
        let mut shapes = Vec::with_capacity(link.shapes.len());
        for s in link.shapes.drain(..) {
            let Geometry::Mesh {
                vertices,
                triangles,
                source,
            } = &s.geometry
            else {
                shapes.push(s);
                continue;
            };
            let points: Vec<Vector> = vertices.iter().map(|p| to_vec(&p.coords)).collect();
            let mut parts: Vec<(Vec<Vector>, Vec<[u32; 3]>)> = Vec::new();
            if decompose {
                let d = VHACD::decompose(&VHACDParameters::default(), &points, triangles, true);
                parts = d
                    .compute_exact_convex_hulls(&points, triangles)
                    .into_iter()
                    .filter(|(v, t)| v.len() >= 4 && !t.is_empty())
                    .collect();
            }
            if parts.is_empty() {
                match try_convex_hull(&joggled(&points)) {
                    Ok(h) => parts.push(h),
                    Err(_) => {
                        shapes.push(s);
                        continue;
                    }
                }
            }
            for (v, t) in parts {
                shapes.push(LinkShape {
                    origin: s.origin,
                    geometry: Geometry::Mesh {
                        vertices: v.iter().map(|p| Point3::from(from_vec(*p))).collect(),
                        triangles: Arc::from(t),
                        source: source.clone(),
                    },
                });
            }
        }
        link.shapes = shapes;
    }
}

/// How reports name shape `shape` of link `link`: its index among the link's collision
/// shapes (URDF order; a mesh split into convex parts gives one index per part) and its
/// kind, e.g. `1 (mesh finger.stl)`, `0 (capsule)`.
pub fn shape_label(robot: &Robot, link: usize, shape: usize) -> String {
    let kind = match robot.links.get(link).and_then(|l| l.shapes.get(shape)) {
        None => return shape.to_string(),
        Some(s) => match &s.geometry {
            Geometry::Sphere { .. } => "sphere".to_string(),
            Geometry::Box { .. } => "box".to_string(),
            Geometry::Cylinder { .. } => "cylinder".to_string(),
            Geometry::Capsule { .. } => "capsule".to_string(),
            Geometry::Mesh { source, .. } => {
                let file = source.rsplit(['/', '\\']).next().unwrap_or(source);
                format!("mesh {file}")
            }
        },
    };
    format!("{shape} ({kind})")
}

/// The parry shape of an obstacle, in its body frame.
pub fn obstacle_shape(s: &ObstacleShape) -> SharedShape {
    match *s {
        ObstacleShape::Ball { radius } => SharedShape::new(Ball::new(radius)),
        ObstacleShape::Cuboid { half_extents } => {
            SharedShape::new(Cuboid::new(to_vec(&half_extents)))
        }
        ObstacleShape::Capsule {
            half_height,
            radius,
        } => SharedShape::new(Capsule::new_z(half_height, radius)),
        ObstacleShape::Point => SharedShape::new(Ball::new(POINT_RADIUS)),
        ObstacleShape::Mesh { ref vertices, .. } => hull(vertices),
    }
}

/// A shape's local bounding sphere as (centre, radius).
fn bounding_sphere(shape: &SharedShape) -> (Point3<f64>, f64) {
    let b = shape.compute_local_bounding_sphere();
    (Point3::from(from_vec(b.center)), b.radius)
}

/// A shape attached to a link, for distance queries.
#[derive(Clone)]
pub struct PlacedShape {
    /// The parry shape.
    pub shape: SharedShape,
    /// Its pose in the link frame.
    pub local: Isometry3<f64>,
    /// Radius about its axis (for |OC| of eq. 5) \[m\].
    pub radius: f64,
    /// Bounding sphere in the link frame (centre, radius): a cheap lower bound on
    /// distances before the exact query.
    pub bound: (Point3<f64>, f64),
}

impl std::fmt::Debug for PlacedShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlacedShape")
            .field("shape", &self.shape.shape_type())
            .field("local", &self.local)
            .field("radius", &self.radius)
            .finish_non_exhaustive()
    }
}

/// An obstacle's shape in its body frame, with its bounding sphere.
#[derive(Clone)]
pub struct BodyShape {
    /// The parry shape.
    pub shape: SharedShape,
    /// Bounding sphere in the body frame (centre, radius).
    pub bound: (Point3<f64>, f64),
}

impl std::fmt::Debug for BodyShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BodyShape")
            .field("shape", &self.shape.shape_type())
            .field("bound", &self.bound)
            .finish()
    }
}

/// Every shape of a scene.
#[derive(Debug, Clone)]
pub struct SceneShapes {
    /// The shapes of each chain link (empty for a link without collision geometry).
    pub links: Vec<Vec<PlacedShape>>,
    /// The shape of each obstacle.
    pub obstacles: Vec<BodyShape>,
    /// The link pairs checked for self-collision (see [`super::self_collision_pairs`]).
    pub self_pairs: Vec<(usize, usize)>,
    /// (link, obstacle) index pairs left out of every measurement (`[judge] ignore`):
    /// never a distance, a touch or a clearance, so neither judged nor avoided.
    pub ignored: Vec<(usize, usize)>,
}

impl SceneShapes {
    /// The shapes of `robot`'s links and of `obstacles`.
    pub fn new(robot: &Robot, obstacles: &[Obstacle]) -> Self {
        let links: Vec<Vec<PlacedShape>> = robot
            .links
            .iter()
            .map(|link| {
                link.shapes
                    .iter()
                    .map(|s| {
                        let (shape, fix) = link_shape(&s.geometry);
                        let local = s.origin * fix;
                        let (c, r) = bounding_sphere(&shape);
                        let radius = match shape.as_convex_polyhedron() {
                            Some(h) => inscribed_radius(h),
                            None => link_radius(&s.geometry),
                        };
                        PlacedShape {
                            bound: (local * c, r),
                            shape,
                            local,
                            radius,
                        }
                    })
                    .collect()
            })
            .collect();
        let obstacles = obstacles
            .iter()
            .map(|o| {
                let shape = obstacle_shape(&o.shape);
                BodyShape {
                    bound: bounding_sphere(&shape),
                    shape,
                }
            })
            .collect();
        let self_pairs = super::self_collision_pairs(robot, &links, &super::reference_pose(robot));
        SceneShapes {
            links,
            obstacles,
            self_pairs,
            ignored: Vec::new(),
        }
    }

    /// These shapes with the (link, obstacle) index pairs `pairs` left out of every
    /// measurement.
    pub fn ignoring(mut self, pairs: &[(usize, usize)]) -> Self {
        self.ignored = pairs.to_vec();
        self
    }

    /// Whether the pair of link `link` and obstacle `obstacle` is left out.
    pub fn is_ignored(&self, link: usize, obstacle: usize) -> bool {
        self.ignored.contains(&(link, obstacle))
    }
}
