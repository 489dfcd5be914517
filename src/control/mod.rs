//! One control step from a measurement: critical points → the scheme's QP → joint
//! rates, with a defined safe action when the QP cannot be solved.

mod controller;
mod measurement;
mod sensing;
mod spec;

pub use controller::{Command, Controller, SafeAction};
pub use measurement::{FAR, Measurement, PairDistance, Proximity, SelfDistance, SelfTouch, Touch};
pub use sensing::Sensing;
pub use spec::ControllerSpec;
