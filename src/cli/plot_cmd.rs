//! `clearance plot DIR`: the paper's figures from a run's outputs.

use clearance::report::plot::{self, Format};
use miette::Result;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct PlotArgs {
    /// A run's output directory (holding trace.csv and summary.json).
    dir: PathBuf,
    /// Figure format.
    #[arg(long, value_enum, default_value_t = Format::Svg)]
    format: Format,
}

pub(crate) fn run(a: PlotArgs) -> Result<ExitCode> {
    let files = plot::plot_run(&a.dir, a.format).map_err(|e| miette::miette!("{e}"))?;
    for f in files {
        outln!("wrote {}", f.display())?;
    }
    Ok(ExitCode::SUCCESS)
}
