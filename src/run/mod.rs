//! A whole scenario: the control loop over an engine, judged on the simulated bodies.
//! Produces a [`Summary`], and optionally the per-step trace and the 3D playback.

mod events;
mod files;
mod lock;
mod manifest;
mod metrics;
mod observer;
mod outputs;
mod playback;
mod quantile;
mod runner;
mod summary;
pub mod trace;
mod verdict;
mod verdict_of;

pub use events::{Event, EventLog, JOINT_LIMIT_BAND, What, describe, describe_what, short, story};
pub use files::{AtomicFile, remove_stale_partials, write_atomic};
pub use lock::{FolderLock, Holder, LOCK_FILE, LockError, pid_alive};
pub use manifest::{
    FileEntry, Fnv, Hashing, MANIFEST, ManifestError, RunManifest, check_run_files, fnv1a64,
};
pub use metrics::{HardestSteps, SATURATION_RATE_ERROR, StepMetrics};
pub use observer::{Moment, Observer, run_observed, run_with};
pub use outputs::{
    EVENTS, Notes, OpenRunFile, PLAYBACK, PlaybackRecorder, RUN_FILES, RunFile, SUMMARY, TRACE,
    TraceWriter, run, run_into, run_into_locked, run_recorded, run_to_dir, run_to_dir_with_events,
};
pub use playback::{BodyView, Frame, PackedPose, Playback, ShapeView};
pub use quantile::quantile;
pub use runner::{GoalError, RatesError, Runner, StepRecord, rates_problem};
pub use summary::{
    Clearance, Contact, ControlTime, Divergence, Expectation, RunStatus, SelfContact, Summary,
};
pub use trace::{Trace, TraceError};
pub use verdict::{Outcome, TaskVerdict};
pub use verdict_of::{VerdictError, verdict};
