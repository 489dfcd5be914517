//! The per-step QP of eq. (7), validated before any solver sees it.

mod problem;

pub use problem::{MAX_MAGNITUDE, MAX_ROWS, MAX_VARIABLES, Qp, QpError};
