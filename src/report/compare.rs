//! One world under several schemes and engines (the cross product): the runs, overlay
//! figures (Fig. 7 and Fig. 9 with one line per run), and a markdown table of what each
//! engine's simulated bodies showed.

#[cfg(feature = "cli")]
use super::plot;
use super::plot::{PlotError, RunOutputs};
use crate::control::SafeAction;
use crate::physics::EngineKind;
use crate::run::trace::col;
use crate::run::{Summary, run_to_dir, write_atomic};
use crate::scheme::Scheme;
use crate::solver::SolverKind;
use crate::world::{World, WorldError};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a comparison could not be made.
#[derive(Debug, Error)]
pub enum CompareError {
    /// The world (with a scheme override) is invalid.
    #[error(transparent)]
    World(#[from] Box<WorldError>),
    /// A run's outputs could not be written.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// One run of the comparison: a scheme on an engine.
#[derive(Debug, Clone)]
pub struct SchemeRun {
    /// The scheme.
    pub scheme: Scheme,
    /// The engine.
    pub engine: EngineKind,
    /// Its name in figures and folder names: the scheme, plus the engine when several
    /// engines were asked for (`inequality-kinematic`).
    pub label: String,
    /// What the run showed.
    pub summary: Summary,
    /// Where its outputs are.
    pub dir: PathBuf,
}

/// How often eq. (5)'s ½‖θ̇‖² was at or below eq. (6)'s (within 0.1 %: the runs'
/// states differ, so equal costs are never bit-equal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostShare {
    /// The engine both runs used.
    pub engine: EngineKind,
    /// Share over all steps.
    pub all: f64,
    /// Share over the steps before either run first fell back to a safe action (after
    /// that the two arms follow different tasks), and the time of that fallback \[s\]; NaN
    /// when it was the first step.
    pub before_fallback: Option<(f64, f64)>,
}

/// One world's runs under several schemes and engines, and what they showed.
#[derive(Debug, Clone)]
pub struct SchemeComparison {
    /// World name.
    pub world: String,
    /// Solver used for every run.
    pub solver: String,
    /// One run per (scheme, engine), schemes outermost, in the order asked.
    pub runs: Vec<SchemeRun>,
    /// The paper's Fig. 9 claim per engine on which both inequality and sign ran.
    pub cost: Vec<CostShare>,
    /// Files written (overlays and the table).
    pub files: Vec<PathBuf>,
}

impl SchemeComparison {
    /// Writes [`Self::markdown`] to `out/comparison.md` and lists it in `files`.
    fn write_markdown(&mut self, out: &Path) -> Result<(), CompareError> {
        let md = out.join("comparison.md");
        write_atomic(&md, self.markdown())?;
        self.files.push(md);
        Ok(())
    }

    /// The markdown table.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "World `{}`, solver `{}`; figures from each engine's simulated bodies.\n\n\
             | scheme | engine | collision free | task | outcome | min clearance [mm] | max tracking error [mm] | RMS tracking error [mm] | mean ½‖θ̇‖² | max ½‖θ̇‖² | main QP unsolved: infeasible / not converged / not built | rejected answers | solver iterations mean / max | row switches [1/s] | max joint acceleration [rad/s²] | saturated steps | rate error RMS [rad/s] | longest safe-action stretch [s] |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
            self.world, self.solver
        );
        for r in &self.runs {
            let m = &r.summary;
            let h = &m.hardest_steps;
            s += &format!(
                "| {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.3} | {:.4} | {:.3} | {} / {} / {} of {} | {} | {:.1} / {} | {:.1} | {:.0} | {} | {:.1e} | {:.2} |\n",
                r.scheme,
                r.engine,
                if m.divergence.is_some() {
                    "**diverged**"
                } else if m.collision_free {
                    "yes"
                } else {
                    "**no**"
                },
                if m.task.kept {
                    format!("kept (≤ {:.1} mm)", 1e3 * m.task.tolerance)
                } else {
                    format!(
                        "**abandoned** {:.2} s, worst {:.1} mm (tolerance {:.1} mm)",
                        m.task.time_off,
                        1e3 * m.task.worst_position_error,
                        1e3 * m.task.tolerance
                    )
                },
                m.outcome,
                1e3 * m.min_clearance.overall,
                1e3 * m.max_tracking_error,
                1e3 * m.rms_tracking_error,
                m.mean_objective,
                m.max_objective,
                m.infeasible_steps,
                m.not_converged_steps,
                m.not_built_steps,
                m.steps,
                m.rejected_answers,
                m.mean_iterations,
                m.max_iterations,
                h.row_switches_per_second,
                h.max_joint_acceleration.iter().copied().fold(0.0, f64::max),
                h.saturated_steps,
                h.rate_error_rms,
                h.longest_off_task
            );
        }
        for c in &self.cost {
            s += &format!(
                "\n{}: ½‖θ̇‖² of `inequality` (eq. 5) was at or below that of `sign` (eq. 6), within 0.1 %, at {:.1} % of all steps",
                c.engine,
                100.0 * c.all
            );
            match c.before_fallback {
                Some((share, t)) if share.is_nan() => {
                    s += &format!(
                        " (a run fell back to a safe action at its first step, t = {t:.3} s).\n"
                    )
                }
                Some((share, t)) => {
                    s += &format!(
                        " and at {:.1} % of the steps before the first fallback to a safe action (t = {t:.3} s).\n",
                        100.0 * share
                    )
                }
                None => s += " (neither run fell back to a safe action).\n",
            }
        }
        s
    }
}

/// Runs `world` (with `sets`) once per scheme and engine into `out/<label>/`, then
/// writes `out/fig7_clearance.<ext>`, `out/fig9_objective.<ext>` and
/// `out/comparison.md`. An empty `engines` runs the world's own engine. Without the
/// feature `cli` (no figures), [`run_schemes`] does the rest.
#[cfg(feature = "cli")]
pub fn compare_schemes(
    world: &Path,
    sets: &[String],
    schemes: &[Scheme],
    engines: &[EngineKind],
    solver: Option<SolverKind>,
    out: &Path,
    format: super::plot::Format,
) -> Result<SchemeComparison, CompareError> {
    let (mut c, outputs) = run_all(world, sets, schemes, engines, solver, out)?;
    let labelled: Vec<(&str, &RunOutputs)> = c
        .runs
        .iter()
        .zip(&outputs)
        .map(|(r, o)| (r.label.as_str(), o))
        .collect();
    let ext = format.ext();
    for (file, mut chart) in [
        ("fig7_clearance", plot::clearance_chart(&labelled)?),
        ("fig9_objective", plot::objective_chart(&labelled)?),
    ] {
        chart.title = format!(
            "{} — {name}, solver {solver}",
            chart.title,
            name = c.world,
            solver = c.solver
        );
        let p = out.join(format!("{file}.{ext}"));
        plot::render(&chart, &p, format)?;
        c.files.push(p);
    }
    c.write_markdown(out)?;
    Ok(c)
}

/// Runs `world` (with `sets`) once per scheme and engine into `out/<label>/`, then
/// writes `out/comparison.md` (no figures: `compare_schemes` draws them too). An
/// empty `engines` runs the world's own engine.
pub fn run_schemes(
    world: &Path,
    sets: &[String],
    schemes: &[Scheme],
    engines: &[EngineKind],
    solver: Option<SolverKind>,
    out: &Path,
) -> Result<SchemeComparison, CompareError> {
    let (mut c, _) = run_all(world, sets, schemes, engines, solver, out)?;
    c.write_markdown(out)?;
    Ok(c)
}

/// The runs and the cost shares, with each run's outputs read back.
fn run_all(
    world: &Path,
    sets: &[String],
    schemes: &[Scheme],
    engines: &[EngineKind],
    solver: Option<SolverKind>,
    out: &Path,
) -> Result<(SchemeComparison, Vec<RunOutputs>), CompareError> {
    let mut runs = Vec::new();
    let mut name = String::new();
    let mut solver_name = String::new();
    let engine_sets: Vec<Option<EngineKind>> = if engines.is_empty() {
        vec![None]
    } else {
        engines.iter().copied().map(Some).collect()
    };
    for &scheme in schemes {
        for &engine in &engine_sets {
            let mut s = sets.to_vec();
            s.push(format!("controller.scheme={scheme}"));
            if let Some(k) = solver {
                s.push(format!("controller.solver={k}"));
            }
            if let Some(e) = engine {
                s.push(format!("sim.engine={e}"));
            }
            let w = World::load_with(world, &s).map_err(Box::new)?;
            name = w.name.clone();
            solver_name = w.controller.solver.to_string();
            let label = match engine {
                Some(e) => format!("{scheme}-{e}"),
                None => scheme.to_string(),
            };
            let dir = out.join(&label);
            let summary = run_to_dir(&w, &dir)?;
            runs.push(SchemeRun {
                scheme,
                engine: w.sim.engine,
                label,
                summary,
                dir,
            });
        }
    }
    let outputs: Vec<RunOutputs> = runs
        .iter()
        .map(|r| RunOutputs::read(&r.dir))
        .collect::<Result<_, _>>()?;
    let mut cost = Vec::new();
    let mut seen: Vec<EngineKind> = Vec::new();
    for r in &runs {
        if seen.contains(&r.engine) {
            continue;
        }
        seen.push(r.engine);
        let find = |s: Scheme| {
            runs.iter()
                .position(|q| q.scheme == s && q.engine == r.engine)
        };
        if let (Some(i), Some(j)) = (find(Scheme::Inequality), find(Scheme::Sign))
            && let Some(c) = cost_share(r.engine, &outputs[i], &outputs[j])
        {
            cost.push(c);
        }
    }
    let c = SchemeComparison {
        world: name,
        solver: solver_name,
        runs,
        cost,
        files: Vec::new(),
    };
    Ok((c, outputs))
}

/// The share of steps with ½‖θ̇‖² of `ineq` ≤ that of `sign` (see [`CostShare`]).
fn cost_share(engine: EngineKind, ineq: &RunOutputs, sign: &RunOutputs) -> Option<CostShare> {
    let (a, b) = (
        ineq.trace.column(col::OBJECTIVE)?,
        sign.trace.column(col::OBJECTIVE)?,
    );
    let (sa, sb) = (
        ineq.trace.text(col::SAFE_ACTION)?,
        sign.trace.text(col::SAFE_ACTION)?,
    );
    let t = ineq.trace.column(col::TIME)?;
    // steps only: the t = 0 rows have no solve
    let first = |s: &RunOutputs| {
        let status = s.trace.text(col::STATUS);
        usize::from(status.is_some_and(|w| w.first().is_some_and(|w| w == col::START)))
    };
    let (k0, k1) = (first(ineq), first(sign));
    let (a, b, sa, sb, t) = (&a[k0..], &b[k1..], &sa[k0..], &sb[k1..], &t[k0..]);
    let n = a.len().min(b.len());
    if n == 0 {
        return None;
    }
    let below = |k: usize| a[k] <= b[k] * (1.0 + 1e-3) + 1e-9;
    let share = |m: usize| (0..m).filter(|&k| below(k)).count() as f64 / m.max(1) as f64;
    let none = SafeAction::None.name();
    let fallback = (0..n).find(|&k| sa[k] != none || sb[k] != none);
    Some(CostShare {
        engine,
        all: share(n),
        before_fallback: fallback.map(|k| (if k > 0 { share(k) } else { f64::NAN }, t[k])),
    })
}
