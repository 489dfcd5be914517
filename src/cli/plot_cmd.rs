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
    // The figures read these: all of one run, or refused (a file that cannot be read
    // at all is refused as such, with its place).
    let names = ["trace.csv", "summary.json", "playback.json", "events.jsonl"];
    match clearance::run::check_run_files(&a.dir, &names) {
        Ok(None) => {}
        Ok(Some(w)) => eprintln!("warning: {w}"),
        Err(e) => {
            plot::RunOutputs::read(&a.dir).map_err(|e| miette::miette!("{e}"))?;
            return Err(miette::miette!("{e}"));
        }
    }
    let files = plot::plot_run(&a.dir, a.format).map_err(|e| miette::miette!("{e}"))?;
    for f in files {
        outln!("wrote {}", f.display())?;
    }
    Ok(ExitCode::SUCCESS)
}
