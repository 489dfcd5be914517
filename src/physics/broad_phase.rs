//! The distance queries' broad phase: each step, the link shapes' bounding spheres in
//! the world, a box around each link's spheres and one around the whole arm. An
//! obstacle whose bounding sphere stays `range` away from the arm's box costs one
//! point–box test; only the links and shapes whose bounds come within reach are
//! queried exactly. (Obstacles move every step, so a tree over them would be refit at
//! the same O(N) as this scan; the arm's few boxes are the hierarchy that pays.)

use super::SceneShapes;
use nalgebra::{Isometry3, Point3};

/// An axis-aligned box.
#[derive(Debug, Clone, Copy)]
struct Aabb {
    min: Point3<f64>,
    max: Point3<f64>,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        min: Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY),
        max: Point3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
    };

    /// Grows the box to hold the sphere (centre, radius).
    fn add_sphere(&mut self, c: &Point3<f64>, r: f64) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(c[k] - r);
            self.max[k] = self.max[k].max(c[k] + r);
        }
    }

    /// Grows the box to hold another.
    fn add(&mut self, b: &Aabb) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(b.min[k]);
            self.max[k] = self.max[k].max(b.max[k]);
        }
    }

    /// Distance from `p` to the box (0 inside; infinite for an empty box).
    fn distance(&self, p: &Point3<f64>) -> f64 {
        if self.min.x > self.max.x {
            return f64::INFINITY;
        }
        let mut s = 0.0;
        for k in 0..3 {
            let e = (self.min[k] - p[k]).max(p[k] - self.max[k]).max(0.0);
            s += e * e;
        }
        s.sqrt()
    }
}

/// The links' bounding volumes at one set of poses. Flat (one buffer of spheres, one
/// of boxes): built twice a step (the measurement and the clearances), so per-link
/// vectors were most of its cost.
#[derive(Debug, Clone)]
pub(crate) struct LinkBounds {
    /// World bounding sphere (centre, radius) of every shape, link by link: link i's
    /// shapes are `spheres[start[i]..start[i + 1]]`.
    spheres: Vec<(Point3<f64>, f64)>,
    /// Where each link's spheres begin (one entry more than links).
    start: Vec<usize>,
    /// Box around each link's spheres.
    boxes: Vec<Aabb>,
    /// Box around every link.
    arm: Aabb,
}

impl LinkBounds {
    /// The bounds of `shapes`' links at `link_poses`.
    pub(crate) fn new(shapes: &SceneShapes, link_poses: &[Isometry3<f64>]) -> Self {
        let links = link_poses.len().min(shapes.links.len());
        let total = shapes.links[..links].iter().map(Vec::len).sum();
        let mut spheres = Vec::with_capacity(total);
        let mut start = Vec::with_capacity(links + 1);
        let mut boxes = Vec::with_capacity(links);
        let mut arm = Aabb::EMPTY;
        for (pose, link) in link_poses.iter().zip(&shapes.links) {
            start.push(spheres.len());
            let mut b = Aabb::EMPTY;
            for s in link {
                let c = pose * s.bound.0;
                b.add_sphere(&c, s.bound.1);
                spheres.push((c, s.bound.1));
            }
            boxes.push(b);
        }
        start.push(spheres.len());
        for b in &boxes {
            arm.add(b);
        }
        LinkBounds {
            spheres,
            start,
            boxes,
            arm,
        }
    }

    /// A lower bound on the distance from a sphere (centre, radius) to every link.
    pub(crate) fn arm_bound(&self, c: &Point3<f64>, r: f64) -> f64 {
        self.arm.distance(c) - r
    }

    /// A lower bound on the distance from a sphere to link `li`.
    pub(crate) fn link_bound(&self, li: usize, c: &Point3<f64>, r: f64) -> f64 {
        self.boxes[li].distance(c) - r
    }

    /// Lower bounds on the distance from a sphere to each shape of link `li`, in the
    /// link's shape order.
    pub(crate) fn shape_bounds<'a>(
        &'a self,
        li: usize,
        c: &'a Point3<f64>,
        r: f64,
    ) -> impl Iterator<Item = f64> + 'a {
        self.spheres[self.start[li]..self.start[li + 1]]
            .iter()
            .map(move |(sc, sr)| (sc - c).norm() - sr - r)
    }
}
