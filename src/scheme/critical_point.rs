//! The critical point C of a link: its point closest to an obstacle O.

use nalgebra::{Matrix3xX, Point3, Unit, Vector3};

/// One link–obstacle pair's closest points, as the obstacle rows need them.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalPoint {
    /// Index of the link in the chain.
    pub link: usize,
    /// Index of the obstacle in the world.
    pub obstacle: usize,
    /// C: the point of the link's surface closest to the obstacle (world) [m].
    pub link_point: Point3<f64>,
    /// O: the obstacle's point closest to the link (world) [m].
    pub obstacle_point: Point3<f64>,
    /// Unit direction from O toward the link (also meaningful when penetrating).
    pub normal: Unit<Vector3<f64>>,
    /// Signed surface clearance [m], negative when penetrating.
    pub distance: f64,
    /// Radius of the link's shape at C [m] (capsule/cylinder/sphere radius, box
    /// half extent): |OC| measured from the link's axis is `distance + radius`.
    pub radius: f64,
    /// Jc: 3×n Jacobian of C as a point of the link.
    pub jacobian: Matrix3xX<f64>,
    /// vO: the obstacle point's velocity [m/s].
    pub obstacle_velocity: Vector3<f64>,
}

impl CriticalPoint {
    /// The paper's C − O, measured from the link's axis: ρ n with ρ = clearance +
    /// radius (kept ≥ radius/2 when penetrating so the row never vanishes) [m].
    pub fn offset(&self) -> Vector3<f64> {
        let rho = (self.distance + self.radius)
            .max(0.5 * self.radius)
            .max(1e-3);
        self.normal.into_inner() * rho
    }
}
