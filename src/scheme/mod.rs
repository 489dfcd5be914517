//! Turning one control step's geometry into a [`Qp`](crate::qp::Qp): the task row
//! Je θ̇ = ṙe, the joint-rate bounds, and one group of rows per critical point, stacked
//! per scheme. One file per row family.

mod bounds;
mod build;
mod critical_point;
mod equality;
mod inequality;
mod kind;
mod params;
mod sign;

pub use bounds::JointRateBounds;
pub use build::{StepInput, build_qp};
pub use critical_point::CriticalPoint;
pub use kind::Scheme;
pub use params::SchemeParams;

use build::{EqualityRow, InequalityRow};
