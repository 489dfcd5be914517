//! `clearance view DIR -o playback.html`: a self-contained 3D playback of a run.

use clearance::run::Playback;
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct ViewArgs {
    /// A run's output directory (holding playback.json).
    dir: PathBuf,
    /// The page to write (default: DIR/playback.html).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub(crate) fn run(a: ViewArgs) -> Result<ExitCode> {
    let path = a.dir.join("playback.json");
    let text =
        clearance::input::read_text(&path, clearance::input::MAX_PLAYBACK_BYTES).map_err(|e| {
            miette!(
                "{}: cannot read ({e}); expected the outputs of `clearance run`",
                path.display()
            )
        })?;
    let playback: Playback = serde_json::from_str(&text).map_err(|e| {
        miette!(
            "{}:{}:{}: {e}; expected the playback.json of `clearance run`",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    let out = a.output.unwrap_or_else(|| a.dir.join("playback.html"));
    clearance::run::write_atomic(&out, clearance::report::view::html(&playback))
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", out.display()))?;
    outln!(
        "wrote {} ({} frames of {})",
        out.display(),
        playback.frames.len(),
        playback.world
    )?;
    Ok(ExitCode::SUCCESS)
}
