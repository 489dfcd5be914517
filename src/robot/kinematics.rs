//! Forward kinematics and point Jacobians of the chain (the paper's Je and Jc).

use super::{JointKind, Robot};
use nalgebra::{Isometry3, Matrix3xX, Point3, Translation3, UnitQuaternion, Vector3};

/// World poses of every link and joint for one joint vector.
#[derive(Debug, Clone)]
pub struct Frames {
    /// `links[i]`: pose of link i in the base frame.
    pub links: Vec<Isometry3<f64>>,
    /// For each movable joint k (joint-vector order): its world axis.
    pub axes: Vec<Vector3<f64>>,
    /// For each movable joint k: a world point on its axis.
    pub origins: Vec<Point3<f64>>,
    /// For each movable joint k: the child link it moves.
    pub child: Vec<usize>,
    /// For each movable joint k: revolute-like (true) or prismatic (false).
    pub rotary: Vec<bool>,
}

impl Robot {
    /// Poses of all links at joint positions `q` (length `dof()`).
    pub fn forward(&self, q: &[f64]) -> Frames {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        let n = self.dof();
        let mut links = Vec::with_capacity(self.links.len());
        let mut axes = Vec::with_capacity(n);
        let mut origins = Vec::with_capacity(n);
        let mut child = Vec::with_capacity(n);
        let mut rotary = Vec::with_capacity(n);
        let mut pose = Isometry3::identity();
        links.push(pose);
        let mut k = 0;
        for (i, j) in self.joints.iter().enumerate() {
            let frame = pose * j.origin;
            let motion = match j.kind {
                JointKind::Fixed => Isometry3::identity(),
                JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&j.axis, q[k]),
                ),
                JointKind::Prismatic => Isometry3::from_parts(
                    Translation3::from(j.axis.into_inner() * q[k]),
                    UnitQuaternion::identity(),
                ),
            };
            if j.kind.is_movable() {
                axes.push(frame.rotation * j.axis.into_inner());
                origins.push(Point3::from(frame.translation.vector));
                child.push(i + 1);
                rotary.push(j.kind != JointKind::Prismatic);
                k += 1;
            }
            pose = frame * motion;
            links.push(pose);
        }
        Frames {
            links,
            axes,
            origins,
            child,
            rotary,
        }
    }

    /// End-effector position: the origin of the tip link \[m\].
    pub fn end_effector(&self, q: &[f64]) -> Point3<f64> {
        let f = self.forward(q);
        Point3::from(f.links[self.tip()].translation.vector)
    }
}

impl Frames {
    /// Origin of link `i` in the base frame \[m\].
    pub fn link_origin(&self, i: usize) -> Point3<f64> {
        Point3::from(self.links[i].translation.vector)
    }

    /// The movable joints (joint-vector order) that move link `link`: those up the chain
    /// from it.
    fn moving(&self, link: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.axes.len()).take_while(move |&k| self.child[k] <= link)
    }

    /// 3×n Jacobian of the world point `p` rigidly attached to link `link`:
    /// ṗ = J θ̇. Columns of joints that do not move `link` are zero (the paper's Jc).
    pub fn point_jacobian(&self, link: usize, p: &Point3<f64>) -> Matrix3xX<f64> {
        let mut j = Matrix3xX::zeros(self.axes.len());
        for k in self.moving(link) {
            let col = if self.rotary[k] {
                self.axes[k].cross(&(p - self.origins[k]))
            } else {
                self.axes[k]
            };
            j.set_column(k, &col);
        }
        j
    }

    /// 3×n angular Jacobian of link `link`: ω = Jω θ̇ (world frame). A revolute joint
    /// that moves the link contributes its world axis, a prismatic joint nothing.
    pub fn angular_jacobian(&self, link: usize) -> Matrix3xX<f64> {
        let mut j = Matrix3xX::zeros(self.axes.len());
        for k in self.moving(link).filter(|&k| self.rotary[k]) {
            j.set_column(k, &self.axes[k]);
        }
        j
    }
}
