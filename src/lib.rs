//! clearance: the obstacle-avoidance scheme of Liu, Hu & Wang (2007) for redundant
//! arms, solved by the simplified dual neural network and checked inside a physics
//! engine (Rapier), beside an ideal kinematic twin.
//!
//! The modules are layers; each imports only those above it in this list:
//! [`robot`] and [`trajectory`] and [`qp`] → [`scheme`] and [`solver`] → [`control`]
//! (one step from a [`Sensed`] snapshot) → [`physics`] (the engines, and the judge's [`Truth`]) → [`world`] (world
//! files) → [`mod@run`] (the loop, judging, outputs) → [`report`] → [`stress`]. Beneath them
//! all, [`input`] holds the bounds every input file is read within (the physical range
//! of numbers, each kind of file's size cap) and the one guarded reader.
//!
//! Run the paper's world in Rapier and in the kinematic twin, and check both verdicts:
//!
//! ```
//! use clearance::{World, run};
//!
//! for engine in ["rapier", "kinematic"] {
//!     let sets = [format!("sim.engine={engine}")];
//!     let world = World::load_with("worlds/paper_circle.toml", &sets)?;
//!     let summary = run(&world, None)?;
//!     assert!(summary.collision_free, "{engine}: {:?}", summary.first_contact);
//!     assert!(summary.max_tracking_error < 6e-4);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
// `!(x > 0.0)` is how this crate rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[macro_use]
mod names;

pub mod control;
pub mod input;
pub mod physics;
pub mod qp;
pub mod report;
pub mod robot;
pub mod run;
pub mod scheme;
pub mod solver;
pub mod stress;
pub mod trajectory;
pub mod world;

pub use control::{
    Controller, ControllerSpec, QpController, RateCommand, SafeAction, Sensed, Sensing,
};
pub use nalgebra::{Point3, UnitQuaternion, Vector3};
pub use physics::{Body, Engine, EngineKind, Obstacle, ObstacleShape, SimSpec, Truth};
pub use qp::{Qp, QpError};
pub use robot::{Robot, RobotError};
pub use run::{Runner, Summary, run, run_to_dir, verdict};
pub use scheme::{Scheme, SchemeParams};
pub use solver::{Solver, SolverKind, Status};
pub use trajectory::{Goal, Motion, Orientation, Task};
pub use world::{World, WorldError};
