//! `clearance view DIR -o playback.html`: a self-contained 3D playback of a run, its
//! events (DIR/events.jsonl, when the run wrote one) as a timeline under the slider.

use clearance::run::{EventLog, Playback};
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct ViewArgs {
    /// A run's output directory (holding playback.json, and events.jsonl for the
    /// timeline).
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
    // events.jsonl: absent in a folder written before runs told their story
    let path = a.dir.join("events.jsonl");
    let events = match path.exists() {
        false => None,
        true => Some(
            EventLog::parse(
                &clearance::input::read_text(&path, clearance::input::MAX_EVENTS_BYTES)
                    .map_err(|e| miette!("{}: cannot read ({e})", path.display()))?,
            )
            .map_err(|(line, e)| {
                miette!(
                    "{}:{line}: not an event: {e}; expected the events.jsonl of `clearance run`",
                    path.display()
                )
            })?,
        ),
    };
    // The page shows these: all of one run, or refused.
    let names = ["playback.json", "events.jsonl"];
    if let Some(w) = clearance::run::check_run_files(&a.dir, &names).map_err(|e| miette!("{e}"))? {
        eprintln!("warning: {w}");
    }
    let out = a.output.unwrap_or_else(|| a.dir.join("playback.html"));
    let page = clearance::report::view::html(&playback, events.as_deref());
    clearance::run::write_atomic(&out, page)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", out.display()))?;
    let story = match &events {
        Some(e) => crate::cli::words::count_s(e.len(), "event"),
        None => "no events.jsonl: no timeline marks".into(),
    };
    outln!(
        "wrote {} ({} of {}, {story})",
        out.display(),
        crate::cli::words::count_s(playback.frames.len(), "frame"),
        playback.world
    )?;
    Ok(ExitCode::SUCCESS)
}
