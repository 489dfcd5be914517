//! A whole scenario: the control loop over an engine, judged on the simulated bodies.
//! Produces a [`Summary`], and optionally the per-step trace and the 3D playback.

mod events;
mod files;
mod metrics;
mod observer;
mod outputs;
mod playback;
mod quantile;
mod runner;
mod summary;
pub mod trace;
mod verdict;

pub use events::{Event, EventLog, JOINT_LIMIT_BAND, What, describe, describe_what, short, story};
pub use files::{AtomicFile, write_atomic};
pub use metrics::{HardestSteps, SATURATION_RATE_ERROR, StepMetrics};
pub use observer::{Moment, Observer, run_observed, run_with};
pub use outputs::{
    EVENTS, OpenRunFile, PLAYBACK, PlaybackRecorder, RUN_FILES, RunFile, SUMMARY, TRACE,
    TraceWriter, run, run_into, run_recorded, run_to_dir, run_to_dir_with_events,
};
pub use playback::{BodyView, Frame, PackedPose, Playback, ShapeView};
pub use quantile::quantile;
pub use runner::{Runner, StepRecord};
pub use summary::{
    Clearance, Contact, ControlTime, Divergence, Expectation, RunStatus, SelfContact, Summary,
};
pub use trace::{Trace, TraceError};
pub use verdict::{Outcome, TaskVerdict};
