//! Agreement between engines: the same worlds, or a sweep's seeds, run on each engine;
//! per case the verdict, clearance, tracking and saturation on each, whether the verdicts
//! agree with the first engine's, and for every disagreement its first diverging step
//! and a cause class — so a verdict can be told apart from one engine's artefact.

use super::{Scenario, scenario, wilson};
use crate::control::SafeAction;
use crate::physics::EngineKind;
use crate::run::{Outcome, Runner, StepRecord};
use crate::solver::Status;
use crate::world::{World, WorldError};
use nalgebra::Point3;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;

/// Two runs have parted at a step where their tools are this far apart \[m\]...
pub const POSITION_TOLERANCE: f64 = 1e-3;
/// ...or their smallest clearances differ by this much \[m\], or one touches and the
/// other does not.
pub const CLEARANCE_TOLERANCE: f64 = 1e-3;

named_enum! {
    /// What first set two engines' runs apart, judged on the steps up to the first
    /// diverging one: the motors, the QP's answers, or the contacts.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
    #[serde(rename_all = "snake_case")]
    pub enum Cause("cause") {
        /// A motor of either run could not follow its command before they parted.
        MotorSaturation = "motor_saturation",
        /// The QP of the two runs ended differently (solved against not, or another
        /// safe action) before they parted, with no motor saturated.
        Solver = "solver",
        /// They parted at or after a contact (one engine touches where the other does not,
        /// or pushes the arm differently): the contact model.
        ContactModel = "contact_model",
        /// None of these: the states drifted apart (integration, rounding).
        Drift = "drift",
    }
}

/// One step as the comparison needs it.
#[derive(Debug, Clone)]
struct Track {
    time: f64,
    tool: Point3<f64>,
    clearance: f64,
    contact: bool,
    /// The links touching a body at this step (sorted).
    links: Vec<usize>,
    saturated: bool,
    solved: bool,
    safe_action: SafeAction,
}

impl Track {
    fn of(r: &StepRecord) -> Self {
        let mut links: Vec<usize> = r.contacts.iter().map(|c| c.0).collect();
        links.sort_unstable();
        links.dedup();
        Track {
            time: r.time,
            tool: r.actual,
            clearance: r.clearance.iter().copied().fold(f64::INFINITY, f64::min),
            contact: !r.contacts.is_empty(),
            links,
            saturated: r.metrics.saturated,
            solved: r.command.report.status == Status::Solved,
            safe_action: r.command.safe_action,
        }
    }
}

/// One engine's run of a case: its figures (from the simulated bodies).
#[derive(Debug, Clone, Serialize)]
pub struct EngineFigures {
    /// The engine.
    pub engine: EngineKind,
    /// The run in one word.
    pub outcome: Outcome,
    /// No arm–obstacle contact.
    pub collision_free: bool,
    /// No contact of the arm with itself.
    pub self_collision_free: bool,
    /// The first contact's link and time \[s\].
    pub first_contact: Option<(String, f64)>,
    /// Every link touching a body at the first contact's step (several links can touch
    /// in one step: which one the summary names first is an ordering, not physics).
    pub first_contact_links: Vec<String>,
    /// Smallest clearance over the run \[m\].
    pub min_clearance: f64,
    /// Largest tracking error \[m\].
    pub max_tracking_error: f64,
    /// Steps at which some motor could not follow its command.
    pub saturated_steps: usize,
    #[serde(skip)]
    steps: Vec<Track>,
}

/// Where two engines' runs first parted, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Divergence {
    /// The engine that disagrees with the first one.
    pub engine: EngineKind,
    /// Time of the first diverging step \[s\]; `None` when no step parted beyond the
    /// tolerances although the verdicts differ.
    pub time: Option<f64>,
    /// What differed there.
    pub what: String,
    /// Its cause class.
    pub cause: Cause,
}

/// One world (or one seed of a sweep) on every engine.
#[derive(Debug, Clone, Serialize)]
pub struct Case {
    /// The world's name.
    pub world: String,
    /// The seed of a sweep's scenario; `None` for the world itself.
    pub seed: Option<u64>,
    /// Each engine's run, in the order asked.
    pub runs: Vec<EngineFigures>,
    /// Every engine's verdict equals the first engine's: collision free or not, self-
    /// collision free or not, and where both collided, a link touching at both first
    /// contacts.
    pub agree: bool,
    /// Largest difference of an engine's min clearance from the first engine's \[m\].
    pub max_clearance_difference: f64,
    /// For each disagreeing engine, its first diverging step and cause.
    pub divergences: Vec<Divergence>,
}

/// The agreement over all cases.
#[derive(Debug, Clone, Serialize)]
pub struct Agreement {
    /// The engines, the first the reference.
    pub engines: Vec<EngineKind>,
    /// Cases whose verdicts agree, of all.
    pub agreeing: usize,
    /// All cases.
    pub cases_run: usize,
    /// The agreeing share's 95 % Wilson interval.
    pub ci95: (f64, f64),
    /// The tolerances that mark a diverging step \[m\].
    pub tolerances: (f64, f64),
    /// Every case.
    pub cases: Vec<Case>,
}

/// What [`agree`] runs: a world as it is, or the scenarios of its `[stress]` seeds.
#[derive(Debug, Clone)]
pub enum Cases<'a> {
    /// The world itself.
    World(&'a World),
    /// Seeds of the world's `[stress]` family.
    Seeds(&'a World, Vec<u64>),
}

fn figures(w: &World, engine: EngineKind) -> EngineFigures {
    let mut w = w.clone();
    w.sim.engine = engine;
    let mut runner = Runner::new(&w);
    let mut steps = Vec::new();
    while !runner.finished() {
        let r = runner.step();
        if runner.diverged() {
            break;
        }
        steps.push(Track::of(&r));
    }
    let s = runner.finish();
    let first_contact_links = steps
        .iter()
        .find(|t| t.contact)
        .map(|t| {
            t.links
                .iter()
                .map(|&l| w.robot.links[l].name.clone())
                .collect()
        })
        .unwrap_or_default();
    EngineFigures {
        engine,
        outcome: s.outcome,
        collision_free: s.collision_free,
        self_collision_free: s.self_collision_free,
        first_contact: s.first_contact.as_ref().map(|c| (c.link.clone(), c.time)),
        first_contact_links,
        min_clearance: s.min_clearance.overall,
        max_tracking_error: s.max_tracking_error,
        saturated_steps: s.hardest_steps.saturated_steps,
        steps,
    }
}

/// Whether `b`'s verdict is `a`'s: both diverged or neither; collision free or not alike,
/// self-collision free or not alike, and where both touched an obstacle, a link touching
/// at both first contacts.
fn same_verdict(a: &EngineFigures, b: &EngineFigures) -> bool {
    let diverged = |f: &EngineFigures| f.outcome == Outcome::Diverged;
    if diverged(a) || diverged(b) {
        return diverged(a) == diverged(b);
    }
    // Links are compared where both runs touched an obstacle at a step.
    let links_meet = a.first_contact_links.is_empty()
        || b.first_contact_links.is_empty()
        || a.first_contact_links
            .iter()
            .any(|l| b.first_contact_links.contains(l));
    a.collision_free == b.collision_free
        && a.self_collision_free == b.self_collision_free
        && links_meet
}

/// The first step at which `b` parts from `a`, and its cause.
fn divergence(a: &EngineFigures, b: &EngineFigures) -> Option<Divergence> {
    let (sa, sb) = (&a.steps, &b.steps);
    let i = (0..sa.len().min(sb.len())).find(|&i| {
        let (x, y) = (&sa[i], &sb[i]);
        x.contact != y.contact
            || (x.tool - y.tool).norm() > POSITION_TOLERANCE
            || (x.clearance - y.clearance).abs() > CLEARANCE_TOLERANCE
    })?;
    let (x, y) = (&sa[i], &sb[i]);
    let what = if x.contact != y.contact {
        format!(
            "{} touches, {} does not",
            if x.contact { a.engine } else { b.engine },
            if x.contact { b.engine } else { a.engine }
        )
    } else if (x.tool - y.tool).norm() > POSITION_TOLERANCE {
        format!("tools {:.1} mm apart", 1e3 * (x.tool - y.tool).norm())
    } else {
        format!(
            "clearances {:.1} and {:.1} mm",
            1e3 * x.clearance,
            1e3 * y.clearance
        )
    };
    // The first step before the parting at which the two runs differed in each respect;
    // the earliest names the cause (a contact that then saturates a motor is the
    // contact's doing).
    let first =
        |differs: &dyn Fn(&Track, &Track) -> bool| (0..i).find(|&k| differs(&sa[k], &sb[k]));
    let candidates = [
        (
            first(&|p, q| p.saturated != q.saturated),
            Cause::MotorSaturation,
        ),
        (
            first(&|p, q| p.solved != q.solved || p.safe_action != q.safe_action),
            Cause::Solver,
        ),
        (
            first(&|p, q| p.contact != q.contact || p.links != q.links),
            Cause::ContactModel,
        ),
    ];
    let cause = candidates
        .iter()
        .filter_map(|(k, c)| k.map(|k| (k, *c)))
        .min_by_key(|(k, _)| *k)
        .map(|(_, c)| c)
        .unwrap_or(if x.contact || y.contact || (0..i).any(|k| sa[k].contact) {
            Cause::ContactModel
        } else {
            Cause::Drift
        });
    Some(Divergence {
        engine: b.engine,
        time: Some(x.time),
        what,
        cause,
    })
}

fn case(world: &World, seed: Option<u64>, engines: &[EngineKind]) -> Case {
    let runs: Vec<EngineFigures> = engines.iter().map(|&e| figures(world, e)).collect();
    let reference = &runs[0];
    let mut divergences = Vec::new();
    let mut agree = true;
    for r in &runs[1..] {
        if !same_verdict(reference, r) {
            agree = false;
            divergences.extend(divergence(reference, r).or(Some(Divergence {
                engine: r.engine,
                time: None,
                what: "no step parted beyond the tolerances".into(),
                cause: Cause::ContactModel,
            })));
        }
    }
    let max_clearance_difference = runs
        .iter()
        .map(|r| (r.min_clearance - reference.min_clearance).abs())
        .fold(0.0, f64::max);
    Case {
        world: world.name.clone(),
        seed,
        runs,
        agree,
        max_clearance_difference,
        divergences,
    }
}

/// Why [`agree`] cannot run.
#[derive(Debug, thiserror::Error)]
pub enum AgreeError {
    /// A world (or a seed's scenario) is wrong.
    #[error(transparent)]
    World(#[from] Box<WorldError>),
    /// Fewer than two engines, or one this build lacks.
    #[error("engines {given}: {why}")]
    Engines {
        /// The engines given.
        given: String,
        /// What was expected.
        why: String,
    },
}

/// Runs every case on every engine (`engines`, the first the reference; cases in
/// parallel on `jobs` threads) and tabulates the agreement.
pub fn agree(
    cases: &[Cases],
    engines: &[EngineKind],
    jobs: usize,
) -> Result<Agreement, AgreeError> {
    let given = || {
        engines
            .iter()
            .map(|e| e.name())
            .collect::<Vec<_>>()
            .join(",")
    };
    if engines.len() < 2 {
        return Err(AgreeError::Engines {
            given: given(),
            why: "expected at least two engines to compare".into(),
        });
    }
    if let Some(e) = engines.iter().find(|e| !e.available()) {
        return Err(AgreeError::Engines {
            given: given(),
            why: EngineKind::parse_available(e.name())
                .err()
                .unwrap_or_default(),
        });
    }
    let mut worlds: Vec<(World, Option<u64>)> = Vec::new();
    for c in cases {
        match c {
            Cases::World(w) => worlds.push(((*w).clone(), None)),
            Cases::Seeds(w, seeds) => {
                let spec = w.stress.as_ref().ok_or_else(|| {
                    AgreeError::World(Box::new(WorldError::at(
                        &w.file,
                        &w.source,
                        None,
                        "no [stress] table; expected one to draw the seeds' scenarios from".into(),
                    )))
                })?;
                for &seed in seeds {
                    let Scenario { world, .. } =
                        scenario(w, spec, seed).map_err(|e| AgreeError::World(Box::new(e)))?;
                    worlds.push((world, Some(seed)));
                }
            }
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| AgreeError::Engines {
            given: given(),
            why: format!("no thread pool: {e}"),
        })?;
    let cases: Vec<Case> = pool.install(|| {
        worlds
            .par_iter()
            .map(|(w, seed)| case(w, *seed, engines))
            .collect()
    });
    let agreeing = cases.iter().filter(|c| c.agree).count();
    Ok(Agreement {
        engines: engines.to_vec(),
        agreeing,
        cases_run: cases.len(),
        ci95: wilson(agreeing, cases.len()),
        tolerances: (POSITION_TOLERANCE, CLEARANCE_TOLERANCE),
        cases,
    })
}

fn mm(x: f64) -> String {
    format!("{:.2}", 1e3 * x)
}

impl Agreement {
    /// The tables of agreement.md: the share, every case's figures per engine, and the
    /// disagreements with their first diverging steps and causes.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let names: Vec<&str> = self.engines.iter().map(|e| e.name()).collect();
        let _ = writeln!(
            s,
            "Verdicts (collision free, self-collision free, a link touching at both first contacts) against {}: {} of {} cases agree ({:.1} %, 95 % CI {:.1}–{:.1} %); engines {}.\n",
            names[0],
            self.agreeing,
            self.cases_run,
            100.0 * self.agreeing as f64 / self.cases_run.max(1) as f64,
            100.0 * self.ci95.0,
            100.0 * self.ci95.1,
            names.join(", ")
        );
        let _ = writeln!(
            s,
            "| world | seed | engine | outcome | first contact | min clearance [mm] | max tracking error [mm] | saturated steps |\n|---|---|---|---|---|---|---|---|"
        );
        for c in &self.cases {
            let seed = c.seed.map_or("-".to_string(), |k| k.to_string());
            for r in &c.runs {
                let fc = r.first_contact.as_ref().map_or("-".to_string(), |(_, t)| {
                    format!("{} at {t:.3} s", r.first_contact_links.join("+"))
                });
                let _ = writeln!(
                    s,
                    "| {}{} | {seed} | {} | {} | {fc} | {} | {} | {} |",
                    c.world,
                    if c.agree { "" } else { " **≠**" },
                    r.engine,
                    r.outcome,
                    mm(r.min_clearance),
                    mm(r.max_tracking_error),
                    r.saturated_steps
                );
            }
        }
        let disagreements: Vec<&Case> = self.cases.iter().filter(|c| !c.agree).collect();
        let _ = writeln!(s, "\nDisagreements: {}", disagreements.len());
        for c in disagreements {
            for d in &c.divergences {
                let at = d.time.map_or("no diverging step".to_string(), |t| {
                    format!("first diverging step at {t:.3} s")
                });
                let _ = writeln!(
                    s,
                    "- {}{}: {} against {}: {at} ({}); cause {}",
                    c.world,
                    c.seed.map_or(String::new(), |k| format!(" seed {k}")),
                    d.engine,
                    names[0],
                    d.what,
                    d.cause
                );
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(t: f64, x: f64, clearance: f64) -> Track {
        Track {
            time: t,
            tool: Point3::new(x, 0.0, 0.0),
            clearance,
            contact: clearance <= 0.0,
            links: Vec::new(),
            saturated: false,
            solved: true,
            safe_action: SafeAction::None,
        }
    }

    fn run(engine: EngineKind, steps: Vec<Track>) -> EngineFigures {
        EngineFigures {
            engine,
            outcome: Outcome::Avoided,
            collision_free: true,
            self_collision_free: true,
            first_contact: None,
            first_contact_links: Vec::new(),
            min_clearance: 0.0,
            max_tracking_error: 0.0,
            saturated_steps: 0,
            steps,
        }
    }

    #[test]
    fn the_first_diverging_step_is_where_a_tolerance_is_first_passed() {
        let a = run(
            EngineKind::Rapier,
            (0..10).map(|k| track(k as f64, 0.0, 0.05)).collect(),
        );
        // Tools part by 0.4 mm a step: past 1 mm at the third step (1.2 mm).
        let b = run(
            EngineKind::Kinematic,
            (0..10)
                .map(|k| track(k as f64, 4e-4 * k as f64, 0.05))
                .collect(),
        );
        let d = divergence(&a, &b).unwrap();
        assert_eq!((d.time, d.cause), (Some(3.0), Cause::Drift));
        assert!(d.what.contains("1.2 mm apart"), "{}", d.what);
        assert!(divergence(&a, &a).is_none());
    }

    #[test]
    fn the_cause_is_saturation_then_the_solver_then_a_contact() {
        let base: Vec<Track> = (0..6).map(|k| track(k as f64, 0.0, 0.05)).collect();
        let a = run(EngineKind::Rapier, base.clone());
        // Where both engines collide, a link touching at both first contacts is one
        // verdict, whichever link each summary names first.
        let hit = |links: &[&str]| {
            let mut r = run(EngineKind::Kinematic, Vec::new());
            r.collision_free = false;
            r.first_contact_links = links.iter().map(|l| l.to_string()).collect();
            r
        };
        assert!(same_verdict(&hit(&["S2", "S3"]), &hit(&["S3"])));
        assert!(!same_verdict(&hit(&["S2"]), &hit(&["S3"])));
        assert!(!same_verdict(&a, &hit(&["S3"])));
        // A diverged run agrees with a diverged one only.
        let mut gone = run(EngineKind::Kinematic, Vec::new());
        (gone.outcome, gone.collision_free) = (Outcome::Diverged, false);
        assert!(same_verdict(&gone, &gone.clone()));
        assert!(!same_verdict(&gone, &hit(&[])));
        // A touch at step 4 only on b: the contact model, unless something came first.
        let mut touch = base.clone();
        touch[4].clearance = -1e-3;
        touch[4].contact = true;
        let d = divergence(&a, &run(EngineKind::Kinematic, touch.clone())).unwrap();
        assert_eq!((d.time, d.cause), (Some(4.0), Cause::ContactModel));
        assert!(
            d.what.contains("kinematic touches, rapier does not"),
            "{}",
            d.what
        );
        let mut solver = touch.clone();
        solver[2].solved = false;
        let d = divergence(&a, &run(EngineKind::Kinematic, solver.clone())).unwrap();
        assert_eq!(d.cause, Cause::Solver);
        let mut saturated = solver;
        saturated[1].saturated = true;
        let d = divergence(&a, &run(EngineKind::Kinematic, saturated.clone())).unwrap();
        assert_eq!(d.cause, Cause::MotorSaturation);
        // Saturated alike on both is no difference: the solver's step names the cause.
        let mut both = base.clone();
        both[1].saturated = true;
        let d = divergence(
            &run(EngineKind::Rapier, both),
            &run(EngineKind::Kinematic, saturated),
        )
        .unwrap();
        assert_eq!(d.cause, Cause::Solver);
        // A contact that differs first, then a saturation: the contact's doing.
        let mut contact_first = base.clone();
        contact_first[1].links = vec![3];
        contact_first[2].saturated = true;
        contact_first[4].contact = true;
        let d = divergence(&a, &run(EngineKind::Kinematic, contact_first)).unwrap();
        assert_eq!(d.cause, Cause::ContactModel);
    }
}
