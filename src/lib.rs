//! clearance: the obstacle-avoidance scheme of Liu, Hu & Wang (2007) for redundant
//! arms, solved by the simplified dual neural network and checked inside Rapier.
#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod compare;
pub mod control;
pub mod geometry;
pub mod motion;
pub mod playback;
pub mod plot;
pub mod qp;
pub mod qp_json;
pub mod robot;
pub mod run;
pub mod samples;
pub mod scheme;
pub mod sim;
pub mod solver;
pub mod stress;
pub mod task;
pub mod view;
pub mod world;
