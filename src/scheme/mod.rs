//! Turning one control step's geometry into a [`Qp`](crate::qp::Qp): the task row
//! Je θ̇ = ṙe, the joint-rate bounds, and one group of rows per critical point, stacked
//! per scheme. One file per row family: eq. (5) `inequality`, eq. (6) `sign`, eq. (2)
//! `equality`, and the velocity `damper`.

mod bounds;
mod build;
mod critical_point;
mod damper;
mod equality;
mod inequality;
mod kind;
mod params;
mod sign;

pub use bounds::{JointRateBounds, braking_rate};
pub use build::{RELAX_WEIGHT, StepInput, Tracking, build_qp, build_relaxed_qp};
pub use critical_point::{CriticalPoint, Partner};
pub use kind::Scheme;
pub use params::{Activation, SchemeParams};

use build::{EqualityRow, InequalityRow};
