//! `clearance qp --solver S [FILE]`: solve QPs given as JSON Lines.

use clearance::solver::{NetworkSettings, SolverKind};
use clearance::solver::{QpJson, ResultJson};
use miette::{IntoDiagnostic, Result, WrapErr};
use std::io::{BufRead, BufReader, Write};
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
    /// JSON Lines file of problems (default: standard input).
    file: Option<PathBuf>,
}

pub(crate) fn run(a: Args) -> Result<ExitCode> {
    let (name, input): (String, Box<dyn BufRead>) = match &a.file {
        Some(p) => (
            p.display().to_string(),
            Box::new(BufReader::new(
                std::fs::File::open(p)
                    .into_diagnostic()
                    .wrap_err_with(|| format!("cannot open {}", p.display()))?,
            )),
        ),
        None => ("<stdin>".into(), Box::new(BufReader::new(std::io::stdin()))),
    };
    let settings = NetworkSettings {
        warm_start: !a.cold,
        ..NetworkSettings::default()
    };
    let mut solver = a.solver.build(settings);
    let mut out = std::io::stdout().lock();
    let mut bad = 0;
    for (i, line) in input.lines().enumerate() {
        let line = line
            .into_diagnostic()
            .wrap_err_with(|| format!("reading {name}"))?;
        if line.trim().is_empty() {
            continue;
        }
        let parsed = serde_json::from_str::<QpJson>(&line)
            .map_err(|e| e.to_string())
            .and_then(|j| j.to_qp());
        match parsed {
            Ok(qp) => {
                let sol = solver.solve(&qp);
                let json = serde_json::to_string(&ResultJson::from(&sol)).into_diagnostic()?;
                writeln!(out, "{json}").into_diagnostic()?;
            }
            Err(e) => {
                bad += 1;
                eprintln!("{name}:{}: {e}", i + 1);
                let json = serde_json::json!({ "line": i + 1, "error": e });
                writeln!(out, "{json}").into_diagnostic()?;
            }
        }
    }
    Ok(if bad > 0 {
        ExitCode::from(super::EXIT_BAD_INPUT)
    } else {
        ExitCode::SUCCESS
    })
}
