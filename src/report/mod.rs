//! What a person reads from runs: the paper's figures, comparisons of schemes and
//! engines, and the 3D playback page.

pub mod compare;
pub mod plot;
pub mod view;
