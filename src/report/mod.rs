//! What a person reads from runs: the paper's figures, comparisons of schemes and
//! engines, the 3D playback page, and the run's timeline they both draw; with the feature
//! `mcap`, a run as an MCAP file for Foxglove.

pub mod compare;
#[cfg(feature = "mcap")]
pub mod mcap;
pub mod plot;
pub mod timeline;
pub mod view;
