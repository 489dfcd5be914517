//! Argument parsing and the exit-code contract: 0 ok, 1 an expectation failed, 2 bad input.
//! Standard output goes through [`out!`] / [`outln!`]: a reader that closes the pipe
//! early (`clearance run … | head`) ends the output, never the command or its exit code.
//! Standard error goes through [`write_stderr`]: `eprintln!` is redefined below, before
//! any subcommand's module, so that a failed write to stderr (`2>/dev/full`, a closed
//! pipe) is dropped instead of panicking — there is nowhere left to report it.

/// `print!` to standard output through [`write_stdout`]: a closed pipe stops the output
/// quietly; evaluates to `miette::Result<()>` (another write error is an error).
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*))
    };
}

/// `println!` to standard output through [`write_stdout`] (see [`out!`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` through [`write_stderr`]: shadows the standard macro in this module and
/// every module declared after it, so no write to standard error can panic.
macro_rules! eprintln {
    ($($arg:tt)*) => {
        $crate::cli::write_stderr(format_args!("{}\n", format_args!($($arg)*)))
    };
}

mod agree_cmd;
mod compare_cmd;
mod explain_cmd;
#[cfg(feature = "mcap")]
mod export_cmd;
mod plot_cmd;
mod qp_cmd;
mod robot_cmd;
pub(crate) mod run_cmd;
mod stress_cmd;
mod view_cmd;
pub(crate) mod words;

use clap::{Parser, Subcommand};
use std::fmt;
use std::io::{ErrorKind, Write};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a write to standard output found the pipe closed by its reader.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Writes to the locked standard output. Once the reader has closed the pipe, this and
/// every later write is dropped quietly (the reader chose to stop reading; the command
/// goes on and ends with the exit status it would have had). Any other write error
/// (a full disk behind a redirection) is an error, so no output is lost silently.
pub(crate) fn write_stdout(args: fmt::Arguments<'_>) -> miette::Result<()> {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return Ok(());
    }
    match std::io::stdout().lock().write_fmt(args) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => {
            STDOUT_CLOSED.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(miette::miette!("cannot write to standard output: {e}")),
    }
}

/// Writes to standard error, dropping a failed write: a warning or an error message that
/// cannot be written has nowhere else to go, and the exit status still tells.
pub(crate) fn write_stderr(args: fmt::Arguments<'_>) {
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// Whether standard output has been closed by its reader (see [`write_stdout`]).
pub(crate) fn stdout_closed() -> bool {
    STDOUT_CLOSED.load(Ordering::Relaxed)
}

/// Obstacle-avoiding control of redundant arms, checked in physics.
#[derive(Parser)]
#[command(name = "clearance", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Load a URDF chain and print its joints, limits and link positions.
    Robot(robot_cmd::Args),
    /// Solve QPs given as JSON Lines (one problem per line) and print one result per line.
    Qp(qp_cmd::Args),
    /// Run a world file in physics; write summary.json and trace.csv.
    Run(run_cmd::RunArgs),
    /// Validate a world file without running it.
    Check(run_cmd::CheckArgs),
    /// Draw the paper's figures (path, tracking error, clearance, joint rates, objective,
    /// iterations) from a run's output directory.
    Plot(plot_cmd::PlotArgs),
    /// Write a self-contained HTML page that plays a run back in 3D.
    View(view_cmd::ViewArgs),
    /// Print a run's story (events.jsonl): margins entered and left, unsolved stretches,
    /// safe actions, contacts, limits, the task lost and regained; or re-run one seed of
    /// a sweep and print its story.
    Explain(explain_cmd::ExplainArgs),
    /// Export a run's output directory to MCAP for Foxglove (built with `--features mcap`).
    #[cfg(feature = "mcap")]
    Export(export_cmd::ExportArgs),
    /// Run one world under several schemes; overlay figures and a markdown table.
    Compare(compare_cmd::CompareArgs),
    /// Run worlds (or their stress seeds) on several engines; verdicts side by side and
    /// every disagreement with its first diverging step.
    Agree(agree_cmd::AgreeArgs),
    /// Run many seeded scenarios of a world's [stress] table in parallel.
    Stress(stress_cmd::StressArgs),
    /// Merge stress output directories (shards) into one summary.
    StressReport(stress_cmd::ReportArgs),
}

/// Exit status for bad input (files, flags, values).
pub(crate) const EXIT_BAD_INPUT: u8 = 2;

pub(crate) fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { EXIT_BAD_INPUT } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Robot(a) => robot_cmd::run(a),
        Command::Qp(a) => qp_cmd::run(a),
        Command::Run(a) => run_cmd::run(a),
        Command::Check(a) => run_cmd::check(a),
        Command::Plot(a) => plot_cmd::run(a),
        Command::Explain(a) => explain_cmd::run(a),
        Command::Compare(a) => compare_cmd::run(a),
        Command::Agree(a) => agree_cmd::run(a),
        #[cfg(feature = "mcap")]
        Command::Export(a) => export_cmd::run(a),
        Command::View(a) => view_cmd::run(a),
        Command::Stress(a) => stress_cmd::stress(a),
        Command::StressReport(a) => stress_cmd::report(a),
    };
    match result {
        Ok(code) => code,
        Err(report) => {
            eprintln!("{report:?}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}
