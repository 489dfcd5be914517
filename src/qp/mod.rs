//! The per-step QP of eq. (7), validated before any solver sees it, and the
//! independent check of an answer on it: a solution's rows and KKT conditions, an
//! infeasibility certificate in exact arithmetic.

mod certificate;
mod check;
mod exact;
mod gram;
mod problem;

pub use certificate::{Multipliers, certify, equality_fit, proves_infeasible};
pub use check::{SolutionCheck, TOLERANCE, check_solution, row_violation};
pub use problem::{MAX_QP_ENTRY, MAX_ROWS, MAX_VARIABLES, Qp, QpError};
