//! Every figure of one run, written beside its outputs.

use super::{
    Format, PlotError, RunOutputs, clearance_chart, iterations_chart, joint_rate_chart,
    objective_chart, render, render_path, render_with_strip, run_strip, tracking_chart,
};
use std::path::{Path, PathBuf};

/// Writes every figure of one run into `dir`; returns the files written.
pub fn plot_run(dir: &Path, format: Format) -> Result<Vec<PathBuf>, PlotError> {
    let r = RunOutputs::read(dir)?;
    let run = r.describe();
    let label = |quantity: &str| match run.is_empty() {
        true => quantity.to_string(),
        false => format!("{quantity}: {run}"),
    };
    let (tracking, objective, iterations) =
        (label("|rd − re|"), label("½‖θ̇‖²"), label("iterations"));
    let ext = format.ext();
    let mut out = Vec::new();
    let p = dir.join(format!("fig5_path.{ext}"));
    render_path(&r, &p, format)?;
    out.push(p);
    let charts = [
        ("fig6_tracking_error", tracking_chart(&[(&tracking, &r)])?),
        ("fig7_clearance", clearance_chart(&[(&run, &r)])?),
        ("fig8_joint_rates", joint_rate_chart(&r)?),
        ("fig9_objective", objective_chart(&[(&objective, &r)])?),
        ("iterations", iterations_chart(&[(&iterations, &r)])?),
    ];
    // Fig. 7 with the run's timeline strip under it
    let strip = run_strip(&r)?;
    for (name, c) in charts {
        let p = dir.join(format!("{name}.{ext}"));
        match name {
            "fig7_clearance" => render_with_strip(&c, &strip, &p, format)?,
            _ => render(&c, &p, format)?,
        }
        out.push(p);
    }
    Ok(out)
}
