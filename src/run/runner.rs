//! A world run step by step: the engine, the controller, and the running statistics
//! that become the [`Summary`]. Every figure comes from the engine's measurement.

use super::metrics::{StepMetrics, Tally};
use super::summary::{COMPLETED, Clearance, Contact, DIVERGED, Divergence, Summary, expectations};
use crate::control::{Command, Controller, FAR, Measurement, SafeAction};
use crate::physics::{Engine, build_engine, clearances};
use crate::solver::Status;
use crate::world::World;
use nalgebra::Point3;
use std::collections::BTreeMap;
use std::time::Instant;

/// What one step showed, measured on the simulated bodies after the step.
#[derive(Debug, Clone)]
pub struct StepRecord {
    /// Simulated time after the step [s].
    pub time: f64,
    /// The controller's command for the step.
    pub command: Command,
    /// Desired end-effector position at `time`.
    pub desired: Point3<f64>,
    /// Simulated end-effector position at `time`.
    pub actual: Point3<f64>,
    /// |desired − actual| [m].
    pub tracking_error: f64,
    /// Clearance per obstacle at `time` [m] (capped at [`FAR`]).
    pub clearance: Vec<f64>,
    /// Touching (link, obstacle) index pairs at `time`.
    pub contacts: Vec<(usize, usize)>,
    /// Row switch, command jump, rate error and saturation of the step.
    pub metrics: StepMetrics,
}

/// A world being run step by step: the engine, the controller, the last measurement,
/// and the running statistics that become the [`Summary`].
pub struct Runner<'w> {
    world: &'w World,
    engine: Box<dyn Engine>,
    ctrl: Controller,
    r0: Point3<f64>,
    last: Measurement,
    per_obstacle: Vec<f64>,
    sum_sq: f64,
    fallback_iterations: usize,
    iterations: Vec<usize>,
    tally: Tally,
    done: usize,
    start: Instant,
    s: Summary,
}

impl std::fmt::Debug for Runner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runner")
            .field("world", &self.world.name)
            .field("engine", &self.engine.kind())
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

impl<'w> Runner<'w> {
    /// Builds the world's engine and controller and takes the first measurement; no
    /// step yet.
    pub fn new(w: &'w World) -> Self {
        let engine = build_engine(&w.robot, &w.initial_joints, &w.obstacles, &w.sim);
        Self::with_engine(w, engine)
    }

    /// As [`Runner::new`], on an engine of the caller's (built for `w`'s robot, initial
    /// joints and obstacles).
    pub fn with_engine(w: &'w World, engine: Box<dyn Engine>) -> Self {
        let start = Instant::now();
        let ctrl = Controller::new(&w.controller, &w.robot, w.sim.dt);
        let steps = (w.sim.duration / w.sim.dt).round() as usize;
        let last = engine.measure(w.controller.params.measuring_range());
        let r0 = last.tool_position(&w.robot);
        let tally = Tally::new(w.sim.dt, &last.joint_rates);
        Runner {
            world: w,
            engine,
            ctrl,
            r0,
            last,
            per_obstacle: vec![FAR; w.obstacles.len()],
            sum_sq: 0.0,
            fallback_iterations: 0,
            iterations: Vec::with_capacity(steps),
            tally,
            done: 0,
            start,
            s: Summary {
                world: w.name.clone(),
                scheme: w.controller.scheme.to_string(),
                solver: w.controller.solver.to_string(),
                engine: w.sim.engine.to_string(),
                steps,
                dt: w.sim.dt,
                safety_margin: w.controller.params.safety_margin,
                duration: steps as f64 * w.sim.dt,
                status: COMPLETED.into(),
                divergence: None,
                collision_free: true,
                first_contact: None,
                contact_steps: 0,
                max_penetration: 0.0,
                max_tracking_error: 0.0,
                rms_tracking_error: 0.0,
                final_tracking_error: 0.0,
                min_clearance: Clearance {
                    overall: FAR,
                    per_obstacle: BTreeMap::new(),
                },
                infeasible_steps: 0,
                not_converged_steps: 0,
                not_built_steps: 0,
                track_steps: 0,
                avoid_steps: 0,
                hold_steps: 0,
                max_objective: 0.0,
                mean_objective: 0.0,
                mean_iterations: 0.0,
                p99_iterations: 0,
                max_iterations: 0,
                fallback_steps: 0,
                fallback_mean_iterations: 0.0,
                hard_moments: Default::default(),
                wall_time: 0.0,
                realtime_factor: 0.0,
                expectations: Vec::new(),
            },
        }
    }

    /// True once the world's duration has been simulated, or the run diverged.
    pub fn finished(&self) -> bool {
        self.done >= self.s.steps || self.diverged()
    }

    /// True once a measurement was not finite: the run stopped there.
    pub fn diverged(&self) -> bool {
        self.s.divergence.is_some()
    }

    /// The engine (for its shapes and kind).
    pub fn engine(&self) -> &dyn Engine {
        self.engine.as_ref()
    }

    /// The last measurement: taken at the start, then after every step.
    pub fn measurement(&self) -> &Measurement {
        &self.last
    }

    /// The control part of a step: the controller's command from the last measurement
    /// and the task at its time. Moves nothing.
    pub fn control(&mut self) -> Command {
        let desired = self.world.task.desired(&self.r0, self.last.time);
        self.ctrl.step(&self.last, desired)
    }

    /// The physics part: sends `command` to the motors, advances the engine, measures,
    /// and judges the result on the simulated bodies (tracking, clearance, contact).
    pub fn advance(&mut self, command: Command) -> StepRecord {
        let (w, robot) = (self.world, &self.world.robot);
        self.engine.set_joint_rate_targets(&command.rates);
        self.engine.advance();
        let measured = self.engine.measure(w.controller.params.measuring_range());
        if let Some(what) = measured.non_finite() {
            // The run stops here; the step is not counted, and nothing non-finite
            // enters the figures (the record repeats the last finite state).
            self.s.status = DIVERGED.into();
            self.s.collision_free = false;
            self.s.divergence = Some(Divergence {
                time: measured.time,
                what,
            });
            let m = &self.last;
            let actual = m.tool_position(robot);
            let (desired, _) = w.task.desired(&self.r0, m.time);
            return StepRecord {
                time: m.time,
                command,
                desired,
                actual,
                tracking_error: (desired - actual).norm(),
                clearance: clearances(self.engine.shapes(), m),
                contacts: Vec::new(),
                metrics: StepMetrics {
                    row_switch: false,
                    joint_acceleration: 0.0,
                    rate_error: 0.0,
                    saturated: false,
                },
            };
        }
        self.last = measured;
        self.done += 1;
        let s = &mut self.s;
        match command.report.status {
            Status::Solved => {}
            Status::Infeasible => s.infeasible_steps += 1,
            Status::NotConverged => s.not_converged_steps += 1,
            Status::NotBuilt => s.not_built_steps += 1,
        }
        match command.safe_action {
            SafeAction::None => {}
            SafeAction::Track => s.track_steps += 1,
            SafeAction::Avoid => s.avoid_steps += 1,
            SafeAction::Hold => s.hold_steps += 1,
        }
        if let Some(f) = &command.fallback {
            s.fallback_steps += 1;
            self.fallback_iterations += f.iterations;
        }
        s.max_objective = s.max_objective.max(command.objective);
        s.mean_objective += command.objective;
        s.mean_iterations += command.report.iterations as f64;
        s.max_iterations = s.max_iterations.max(command.report.iterations);
        self.iterations.push(command.report.iterations);
        let m = &self.last;
        let time = m.time;
        let actual = m.tool_position(robot);
        let (desired, _) = w.task.desired(&self.r0, time);
        let err = (desired - actual).norm();
        s.max_tracking_error = s.max_tracking_error.max(err);
        s.final_tracking_error = err;
        self.sum_sq += err * err;
        let clear = clearances(self.engine.shapes(), m);
        if let Some(t) = m.touches.first() {
            s.contact_steps += 1;
            s.collision_free = false;
            s.first_contact.get_or_insert_with(|| Contact {
                time,
                link: robot.links[t.link].name.clone(),
                obstacle: w.obstacles[t.obstacle].name.clone(),
                depth: t.depth,
                force: t.force,
            });
        }
        for t in &m.touches {
            s.max_penetration = s.max_penetration.max(t.depth);
        }
        let mut contacts: Vec<(usize, usize)> =
            m.touches.iter().map(|t| (t.link, t.obstacle)).collect();
        contacts.sort_unstable();
        for (lo, c) in self.per_obstacle.iter_mut().zip(&clear) {
            *lo = lo.min(*c);
        }
        let metrics = self.tally.step(&command, m);
        StepRecord {
            time,
            command,
            desired,
            actual,
            tracking_error: err,
            clearance: clear,
            contacts,
            metrics,
        }
    }

    /// One whole step: [`Runner::control`] then [`Runner::advance`].
    pub fn step(&mut self) -> StepRecord {
        let c = self.control();
        self.advance(c)
    }

    /// The summary of the steps taken, with the world's expectations checked.
    pub fn finish(self) -> Summary {
        let mut s = self.s;
        let n = self.done.max(1) as f64;
        s.steps = self.done;
        s.duration = self.done as f64 * self.world.sim.dt;
        s.rms_tracking_error = (self.sum_sq / n).sqrt();
        s.mean_objective /= n;
        s.mean_iterations /= n;
        let mut its = self.iterations;
        its.sort_unstable();
        if let Some(last) = its.len().checked_sub(1) {
            s.p99_iterations = its[(0.99 * last as f64).round() as usize];
        }
        if s.fallback_steps > 0 {
            s.fallback_mean_iterations = self.fallback_iterations as f64 / s.fallback_steps as f64;
        }
        for (o, m) in self.world.obstacles.iter().zip(&self.per_obstacle) {
            s.min_clearance.per_obstacle.insert(o.name.clone(), *m);
        }
        s.min_clearance.overall = self.per_obstacle.iter().copied().fold(FAR, f64::min);
        s.wall_time = self.start.elapsed().as_secs_f64();
        s.realtime_factor = s.duration / s.wall_time.max(1e-9);
        s.hard_moments = self.tally.finish(s.duration);
        s.expectations = expectations(&self.world.expect, &s);
        s
    }
}
