//! Run observers: whatever watches a run — trace.csv, playback.json, events.jsonl, or a
//! library user's own — is told of the start, each step and the summary, in that order.
//! A new output is one type implementing [`Observer`], attached to [`run_observed`].

use super::{Runner, StepRecord, Summary};
use crate::physics::{SceneShapes, Truth};
use crate::world::World;

/// What an observer sees of a run at each of its moments.
#[derive(Debug)]
pub struct Moment<'a> {
    /// The world being run.
    pub world: &'a World,
    /// The engine's shapes (links and obstacles).
    pub shapes: &'a SceneShapes,
    /// The judge's truth: the engine's snapshot at the start, or after the step.
    pub truth: &'a Truth,
    /// The start's record, or the step's.
    pub record: &'a StepRecord,
}

/// Watches a run. Every method may fail with an I/O error, which stops the run.
pub trait Observer {
    /// The start state (t = 0), before any step.
    fn start(&mut self, at: &Moment) -> std::io::Result<()>;
    /// One step, after the engine measured it.
    fn step(&mut self, at: &Moment) -> std::io::Result<()>;
    /// The run's summary, once it finished (completed or diverged).
    fn finish(&mut self, _summary: &Summary) -> std::io::Result<()> {
        Ok(())
    }
}

/// Runs the world, telling every observer of the start, each step and the summary.
pub fn run_observed(w: &World, observers: &mut [&mut dyn Observer]) -> std::io::Result<Summary> {
    run_with(Runner::new(w), observers)
}

/// Runs `runner` (e.g. one with a controller of the caller's, [`Runner::with_controller`])
/// to its end, telling every observer of the start, each step and the summary.
pub fn run_with(
    mut runner: Runner,
    observers: &mut [&mut dyn Observer],
) -> std::io::Result<Summary> {
    let w = runner.world();
    let start = runner.start_record();
    for o in observers.iter_mut() {
        o.start(&Moment {
            world: w,
            shapes: runner.engine().shapes(),
            truth: runner.truth(),
            record: &start,
        })?;
    }
    while !runner.finished() {
        let r = runner.step();
        if runner.diverged() {
            break;
        }
        for o in observers.iter_mut() {
            o.step(&Moment {
                world: w,
                shapes: runner.engine().shapes(),
                truth: runner.truth(),
                record: &r,
            })?;
        }
    }
    let s = runner.finish();
    for o in observers.iter_mut() {
        o.finish(&s)?;
    }
    Ok(s)
}
