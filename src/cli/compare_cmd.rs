//! `clearance compare WORLD --schemes ... [--engines ...]`: one world under several
//! schemes and engines.

use clearance::physics::EngineKind;
use clearance::report::compare;
use clearance::report::plot::Format;
use clearance::scheme::Scheme;
use clearance::solver::SolverKind;
use miette::{Result, miette};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub(crate) struct CompareArgs {
    /// The world file (TOML).
    world: PathBuf,
    /// Comma-separated schemes.
    #[arg(long, default_value_t = every_scheme())]
    schemes: String,
    /// Comma-separated engines (rapier, kinematic, and mujoco in builds with the feature
    /// `mujoco`); every scheme runs on each
    /// (default: the world's engine only).
    #[arg(long)]
    engines: Option<String>,
    /// Solver for every scheme (default: the world's).
    #[arg(long)]
    solver: Option<String>,
    /// Output directory (default: out/<world file stem>-compare, relative to the working
    /// folder).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Figure format.
    #[arg(long, value_enum, default_value_t = Format::Svg)]
    format: Format,
    /// Override a world value (as for `run`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

/// The default of `--schemes`: every scheme, in the scheme module's order.
fn every_scheme() -> String {
    Scheme::ALL.map(Scheme::name).join(",")
}

pub(crate) fn run(a: CompareArgs) -> Result<ExitCode> {
    let schemes: Vec<Scheme> = a
        .schemes
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<Scheme>()
                .map_err(|e| miette!("--schemes: {e}"))
        })
        .collect::<Result<_>>()?;
    let engines: Vec<EngineKind> = match &a.engines {
        None => Vec::new(),
        Some(list) => list
            .split(',')
            .map(|s| EngineKind::parse_available(s.trim()).map_err(|e| miette!("--engines: {e}")))
            .collect::<Result<_>>()?,
    };
    let solver = a
        .solver
        .as_deref()
        .map(|s| {
            s.parse::<SolverKind>()
                .map_err(|e| miette!("--solver: {e}"))
        })
        .transpose()?;
    let stem = a
        .world
        .file_stem()
        .map_or("world".into(), |s| s.to_string_lossy());
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{stem}-compare")));
    let c = compare::compare_schemes(
        &a.world, &a.sets, &schemes, &engines, solver, &out, a.format,
    )
    .map_err(|e| match e {
        compare::CompareError::World(w) => miette::Report::new(*w),
        other => miette!("{other}"),
    })?;
    out!("{}", c.markdown())?;
    for f in &c.files {
        outln!("wrote {}", f.display())?;
    }
    Ok(ExitCode::SUCCESS)
}
