//! `clearance qp --solver S [FILE]`: solve QPs given as JSON Lines.
//!
//! Every non-blank line gets exactly one output line, whatever it holds: a result, or
//! `{"line": N, "error": "..."}` (also on stderr as `FILE:N: ...`) for a line that is not
//! UTF-8, too long, not a valid QP, or whose solve panicked. A closed stdout ends the
//! stream with the exit status so far.

use clearance::solver::{MAX_LINE_BYTES, NetworkSettings, Solver, SolverKind};
use clearance::solver::{QpJson, ResultJson};
use miette::{IntoDiagnostic, Result, WrapErr};
use std::cell::RefCell;
use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// sdnn, dnn or clarabel.
    #[arg(long, default_value = "sdnn")]
    solver: SolverKind,
    /// Solve every line from a zero state instead of warm-starting from the previous line.
    #[arg(long)]
    cold: bool,
    /// JSON Lines file of problems, a regular file (default: standard input, for streams).
    file: Option<PathBuf>,
}

/// One line of input, read as bytes.
enum Line {
    /// The line without its newline.
    Text(Vec<u8>),
    /// Longer than [`MAX_LINE_BYTES`]; the rest of it was skipped unread into memory.
    TooLong,
}

/// Reads the next line into `buf`, never holding more than `MAX_LINE_BYTES` + 1 bytes of
/// it; `None` at the end of the input.
fn next_line(input: &mut dyn BufRead, buf: &mut Vec<u8>) -> std::io::Result<Option<Line>> {
    buf.clear();
    let cap = MAX_LINE_BYTES as u64 + 1;
    let got = Read::take(&mut *input, cap).read_until(b'\n', buf)?;
    if got == 0 {
        return Ok(None);
    }
    if buf.last() == Some(&b'\n') {
        buf.pop();
        return Ok(Some(Line::Text(std::mem::take(buf))));
    }
    if buf.len() <= MAX_LINE_BYTES {
        return Ok(Some(Line::Text(std::mem::take(buf)))); // the last line, unterminated
    }
    // Too long: skip to the end of the line without storing it.
    loop {
        let chunk = input.fill_buf()?;
        if chunk.is_empty() {
            break;
        }
        if let Some(pos) = chunk.iter().position(|&c| c == b'\n') {
            input.consume(pos + 1);
            break;
        }
        let len = chunk.len();
        input.consume(len);
    }
    Ok(Some(Line::TooLong))
}

thread_local! {
    /// Set while a solve runs under `catch_unwind`: the panic hook then records where
    /// the panic happened for the error line instead of printing the default report.
    static GUARDED: RefCell<Option<Option<String>>> = const { RefCell::new(None) };
}

/// Runs `f` with panics reported as error lines only (see [`GUARDED`]); returns `f`'s
/// value and the location of a panic that happened inside it, if any.
fn guarded<T>(f: impl FnOnce() -> T) -> (T, Option<String>) {
    GUARDED.with(|g| *g.borrow_mut() = Some(None));
    let value = f();
    let location = GUARDED.with(|g| g.borrow_mut().take().flatten());
    (value, location)
}

/// Installs (once per process: `clearance qp` runs once) a panic hook that stays quiet
/// inside [`guarded`] and hands every other panic to the default hook.
fn install_panic_hook() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let recorded = GUARDED.with(|g| match g.borrow_mut().as_mut() {
            Some(slot) => {
                *slot = info.location().map(|l| l.to_string());
                true
            }
            None => false,
        });
        if !recorded {
            default_hook(info);
        }
    }));
}

/// The answer to one line: a result, or the message for its error line.
fn answer(line: Line, solver: &mut dyn Solver) -> Option<Result<ResultJson, String>> {
    let bytes = match line {
        Line::TooLong => {
            return Some(Err(format!(
                "line longer than {MAX_LINE_BYTES} bytes (the limit); skipped"
            )));
        }
        Line::Text(bytes) => bytes,
    };
    let text = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => return Some(Err(format!("not UTF-8: {}", e.utf8_error()))),
    };
    if text.trim().is_empty() {
        return None;
    }
    Some(QpJson::parse(&text).and_then(|j| j.to_qp()).and_then(|qp| {
        let (solved, at) = guarded(|| ResultJson::solve(solver, &qp));
        solved.map_err(|e| match at {
            Some(at) => format!("{e} (at {at})"),
            None => e,
        })
    }))
}

pub(crate) fn run(a: Args) -> Result<ExitCode> {
    let (name, mut input): (String, Box<dyn BufRead>) = match &a.file {
        Some(p) => (
            p.display().to_string(),
            // a regular file only (a FIFO could block the open forever, a device never
            // end); a stream comes on standard input. Memory is bounded per line.
            Box::new(BufReader::new(
                clearance::input::open_regular(p, u64::MAX)
                    .into_diagnostic()
                    .wrap_err_with(|| {
                        format!(
                            "cannot read {} (a stream goes to standard input: clearance qp < FILE)",
                            p.display()
                        )
                    })?,
            )),
        ),
        None => ("<stdin>".into(), Box::new(BufReader::new(std::io::stdin()))),
    };
    let settings = NetworkSettings {
        warm_start: !a.cold,
        ..NetworkSettings::default()
    };
    let mut solver = a.solver.build(settings);
    install_panic_hook();
    let mut bad = 0;
    let mut buf = Vec::new();
    let mut number = 0;
    while let Some(line) = next_line(input.as_mut(), &mut buf)
        .into_diagnostic()
        .wrap_err_with(|| format!("reading {name}"))?
    {
        number += 1;
        let json = match answer(line, solver.as_mut()) {
            None => continue,
            Some(Ok(result)) => serde_json::to_string(&result).into_diagnostic()?,
            Some(Err(e)) => {
                bad += 1;
                eprintln!("{name}:{number}: {e}");
                serde_json::json!({ "line": number, "error": e }).to_string()
            }
        };
        outln!("{json}")?;
        if super::stdout_closed() {
            break; // the reader has gone: stop, with the exit status so far
        }
    }
    Ok(if bad > 0 {
        ExitCode::from(super::EXIT_BAD_INPUT)
    } else {
        ExitCode::SUCCESS
    })
}
