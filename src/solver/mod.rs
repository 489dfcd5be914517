//! QP solvers behind one trait: the SDNN of the paper (eq. 8), the dual neural network
//! of Zhang & Wang 2004, and Clarabel as the exact reference; each answer checked on
//! the QP as posed ([`Checked`]).

mod active_set;
mod checked;
mod clarabel;
mod dnn;
mod json;
mod kind;
mod network;
mod null_space;
mod reduce;
// Test and bench fixtures (reproducible PA10 QPs), not an interface for users.
#[doc(hidden)]
pub mod samples;
mod sdnn;
mod solution;
mod span;

pub use checked::Checked;
pub use clarabel::ClarabelSolver;
pub use dnn::Dnn;
pub use json::{MAX_LINE_BYTES, QpJson, ResultJson};
pub use kind::{Solver, SolverKind};
pub use network::NetworkSettings;
pub use reduce::Reducing;
pub use sdnn::Sdnn;
pub use solution::{Solution, SolveReport, Status};
