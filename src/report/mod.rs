//! What a person reads from runs: the paper's figures, comparisons of schemes and
//! engines, the 3D playback page, and the run's timeline they both draw.

pub mod compare;
pub mod plot;
pub mod timeline;
pub mod view;
