//! One control step from what the sensors report: the [`Controller`] interface, and the
//! paper's QP controller (critical points → the scheme's QP → joint rates, with a
//! defined safe action when the QP cannot be solved).

mod command;
mod controller;
mod qp_controller;
mod sensed;
mod sensing;
mod spec;

pub use command::{RateCommand, SafeAction};
pub use controller::Controller;
pub use qp_controller::QpController;
pub use sensed::{FAR, PairDistance, Proximity, SelfDistance, Sensed};
pub use sensing::Sensing;
pub use spec::ControllerSpec;
