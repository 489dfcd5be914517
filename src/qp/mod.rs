//! The per-step QP of eq. (7), validated before any solver sees it.

mod problem;

pub use problem::{Qp, QpError};
