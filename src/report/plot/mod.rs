//! The paper's figures from a run's outputs (`trace.csv`, `summary.json`): path (Fig. 5),
//! tracking error (Fig. 6), clearance (Fig. 7), joint rates (Fig. 8), ½‖θ̇‖² (Fig. 9),
//! and solver iterations; plus overlays of several runs for comparisons. Under one run's
//! Fig. 7, the run's timeline strip (status, safe action, contact; margin and contact
//! marks).

mod chart;
mod error;
mod figures;
mod outputs;
mod path;
mod png_text;
mod run_figures;
mod strip;

pub use chart::{Chart, Format, Series, render, render_with_strip};
pub use error::PlotError;
pub use figures::{
    clearance_chart, iterations_chart, joint_rate_chart, objective_chart, tracking_chart,
};
pub use outputs::RunOutputs;
pub use path::render_path;
pub use run_figures::plot_run;
pub use strip::{KeyItem, Spans, Strip, run_strip};
