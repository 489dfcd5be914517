//! The paper's figures from a run's outputs (`trace.csv`, `summary.json`): path (Fig. 5),
//! tracking error (Fig. 6), clearance (Fig. 7), joint rates (Fig. 8), ½‖θ̇‖² (Fig. 9),
//! and solver iterations; plus overlays of several runs for comparisons. Under one run's
//! Fig. 7, the run's timeline strip (status, safe action, contact; margin and contact
//! marks).
//!
//! What the figures hold ([`Chart`], [`Strip`], the `*_chart` builders, [`RunOutputs`])
//! is always built; drawing them to SVG or PNG (`render`, `render_path`,
//! `plot_run`) needs the default feature `cli` (plotters and its fonts).

mod chart;
#[cfg(feature = "cli")]
mod draw;
mod error;
mod figures;
mod outputs;
#[cfg(feature = "cli")]
mod path;
#[cfg(feature = "cli")]
mod png_text;
#[cfg(feature = "cli")]
mod run_figures;
mod strip;

pub use chart::{Chart, Format, Series};
#[cfg(feature = "cli")]
pub use draw::{render, render_with_strip};
pub use error::PlotError;
pub use figures::{
    clearance_chart, iterations_chart, joint_rate_chart, objective_chart, tracking_chart,
};
pub use outputs::RunOutputs;
#[cfg(feature = "cli")]
pub use path::render_path;
#[cfg(feature = "cli")]
pub use run_figures::plot_run;
pub use strip::{KeyItem, Spans, Strip, run_strip};
