//! `clearance export DIR --mcap OUT.mcap` (feature `mcap`): a run as an MCAP file for
//! Foxglove (`clearance::report::mcap`).

use miette::{Result, miette};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct ExportArgs {
    /// A run's output directory (holding playback.json, and trace.csv for one
    /// /clearance message a step).
    dir: PathBuf,
    /// The MCAP file to write (refused if it exists, unless --force).
    #[arg(long, value_name = "OUT.mcap")]
    mcap: PathBuf,
    /// Replace OUT.mcap if it exists.
    #[arg(long)]
    force: bool,
}

pub(crate) fn run(a: ExportArgs) -> Result<ExitCode> {
    if !a.dir.is_dir() {
        return Err(miette!(
            "{}: not a directory; expected a run's output directory (`clearance run WORLD --out DIR`)",
            a.dir.display()
        ));
    }
    // The export reads these: all of one run, or refused.
    let names = ["playback.json", "trace.csv"];
    if let Some(w) = clearance::run::check_run_files(&a.dir, &names).map_err(|e| miette!("{e}"))? {
        eprintln!("warning: {w}");
    }
    let done =
        clearance::report::mcap::export_run(&a.dir, &a.mcap, a.force).map_err(|e| match e {
            clearance::report::mcap::ExportError::Exists { .. } => {
                miette!("{e} (give --force to replace it)")
            }
            e => miette!("{e}"),
        })?;
    let source = match done.from_trace {
        true => "from trace.csv",
        false => "from the frames: no trace.csv",
    };
    outln!(
        "wrote {} ({} bytes: {} /scene messages, {} /clearance messages {source})",
        a.mcap.display(),
        done.bytes,
        done.scene_messages,
        done.clearance_messages
    )?;
    Ok(ExitCode::SUCCESS)
}
