//! The critical point C of a link: the point of one of its collision shapes closest to
//! an obstacle O (or to a shape of another link).

use nalgebra::{Matrix3xX, Point3, Unit, Vector3};

/// What a critical point keeps its link away from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Partner {
    /// Obstacle `i` of the world.
    Obstacle(usize),
    /// Another link of the arm (chain index): self-collision, with the relative
    /// Jacobian J_a − J_b as `jacobian` and no obstacle velocity.
    Link(usize),
}

/// One link–obstacle (or link–link) pair's closest points, as the avoidance rows need
/// them.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalPoint {
    /// Index of the link in the chain.
    pub link: usize,
    /// Index of the link's collision shape C lies on: each shape near a partner is its
    /// own critical point, with its own rows.
    pub shape: usize,
    /// What C is kept away from.
    pub partner: Partner,
    /// For a link partner, the index of its shape O lies on (0 for an obstacle).
    pub partner_shape: usize,
    /// C: the point of the link's surface closest to the partner (world) \[m\].
    pub link_point: Point3<f64>,
    /// O: the partner's point closest to the link (world) \[m\].
    pub obstacle_point: Point3<f64>,
    /// Unit direction from O toward the link (also meaningful when penetrating).
    pub normal: Unit<Vector3<f64>>,
    /// Signed surface clearance \[m\], negative when penetrating.
    pub distance: f64,
    /// Radius of the link's shape at C \[m\] (capsule/cylinder/sphere radius, box
    /// half extent): |OC| measured from the link's axis is `distance + radius`.
    pub radius: f64,
    /// Jc: 3×n Jacobian of C as a point of the link (for a link partner, of C relative to
    /// O on the partner: J_a(C) − J_b(O)).
    pub jacobian: Matrix3xX<f64>,
    /// vO: the obstacle point's velocity [m/s].
    pub obstacle_velocity: Vector3<f64>,
}

impl CriticalPoint {
    /// The paper's C − O, measured from the link's axis: ρ n with ρ = clearance +
    /// radius (kept ≥ radius/2 when penetrating so the row never vanishes) \[m\].
    pub fn offset(&self) -> Vector3<f64> {
        let rho = (self.distance + self.radius)
            .max(0.5 * self.radius)
            .max(1e-3);
        self.normal.into_inner() * rho
    }
}
