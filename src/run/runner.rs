//! A world run step by step: the engine, the controller, and the running statistics
//! that become the [`Summary`]. Every figure comes from the engine's measurement.

use super::metrics::{StepMetrics, Tally};
use super::quantile;
use super::summary::{
    Clearance, Contact, ControlTime, Divergence, RunStatus, SelfContact, Summary, expectations,
};
use super::verdict::{Outcome, VerdictTally};
use crate::control::{Controller, FAR, QpController, RateCommand, SafeAction, Sensed};
use crate::physics::{Engine, Truth, build_engine, clearances, shape_label};
use crate::solver::{SolveReport, Status};
use crate::trajectory::{Goal, Orientation, rotation_error};
use crate::world::World;
use nalgebra::{Isometry3, Point3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, VecDeque};
use std::time::Instant;

/// What one step showed, measured on the simulated bodies after the step.
#[derive(Debug, Clone)]
pub struct StepRecord {
    /// Simulated time after the step \[s\].
    pub time: f64,
    /// The controller's command for the step.
    pub command: RateCommand,
    /// Desired end-effector position at `time`.
    pub desired: Point3<f64>,
    /// Simulated end-effector position at `time`.
    pub actual: Point3<f64>,
    /// |desired − actual| \[m\].
    pub tracking_error: f64,
    /// Angle of R_d R_eᵀ on the simulated tool \[rad\]; 0 for a free orientation.
    pub orientation_error: f64,
    /// Clearance per obstacle at `time` \[m\] (capped at [`FAR`]).
    pub clearance: Vec<f64>,
    /// Touching (link, obstacle) index pairs at `time`.
    pub contacts: Vec<(usize, usize)>,
    /// Row switch, command jump, rate error and saturation of the step.
    pub metrics: StepMetrics,
}

/// A world being run step by step: the engine, the controller, the last measurement,
/// and the running statistics that become the [`Summary`].
///
/// Step a world yourself, e.g. to look at each step's command and clearances:
///
/// ```
/// use clearance::{Runner, World};
///
/// let world = World::load_with("worlds/crossing.toml", &["sim.duration=0.5".into()])?;
/// let mut runner = Runner::new(&world);
/// // The start state (t = 0), then one record per step.
/// let start = runner.start_record();
/// let mut closest = start.clearance.iter().copied().fold(f64::INFINITY, f64::min);
/// while !runner.finished() {
///     let record = runner.step();
///     closest = record.clearance.iter().copied().fold(closest, f64::min);
/// }
/// let summary = runner.finish();
/// assert_eq!(summary.min_clearance.overall, closest);
/// # Ok::<(), clearance::WorldError>(())
/// ```
pub struct Runner<'w> {
    world: &'w World,
    engine: Box<dyn Engine>,
    ctrl: Box<dyn Controller + 'w>,
    start_pose: Isometry3<f64>,
    max_orientation_error: f64,
    min_self_clearance: f64,
    /// The judge's truth: the engine's last snapshot.
    last: Truth,
    /// What the controller sees: the sensed measurements of the last latency + 1 steps,
    /// empty when sensing is exact (the controller then sees `last` itself),
    /// oldest first.
    sensed: VecDeque<Sensed>,
    noise: ChaCha8Rng,
    control_times: Vec<f64>,
    measure_times: Vec<f64>,
    per_obstacle: Vec<f64>,
    sum_sq: f64,
    fallback_iterations: usize,
    iterations: Vec<usize>,
    tally: Tally,
    verdict: VerdictTally,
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
        let ctrl = Box::new(QpController::new(&w.controller, &w.robot, w.sim.dt));
        let steps = (w.sim.duration / w.sim.dt).round() as usize;
        let last = engine.measure(w.controller.params.measuring_range());
        let start_pose = last.exact.link_poses[w.robot.tip()];
        let tally = Tally::new(w.sim.dt, &last.exact.joint_rates);
        // Stream 1 of the seed: independent of the scenario drawn from stream 0.
        let mut noise = ChaCha8Rng::seed_from_u64(w.sensing.seed);
        noise.set_stream(1);
        let sensed = if w.sensing.is_exact() {
            VecDeque::new()
        } else {
            let first = w.sensing.corrupt(&last.exact, &mut noise);
            std::iter::repeat_n(first, w.sensing.latency_steps + 1).collect()
        };
        // The run's minima start at the start state, the t = 0 row of the trace.
        let per_obstacle = clearances(engine.shapes(), &last);
        let min_self_clearance = last.exact.self_clearance();
        let judge = w.judge;
        let mut verdict = VerdictTally::new(
            judge.engaged_within(w.controller.params.safety_margin),
            judge,
            w.orientation != Orientation::Free,
            w.sim.dt,
        );
        verdict.engaged(0.0, guarded_closest(w, &per_obstacle, &last.exact));
        let task = verdict.finish(false);
        Runner {
            world: w,
            engine,
            ctrl,
            start_pose,
            max_orientation_error: 0.0,
            min_self_clearance,
            last,
            sensed,
            noise,
            control_times: Vec::with_capacity(steps),
            measure_times: Vec::with_capacity(steps),
            per_obstacle,
            sum_sq: 0.0,
            fallback_iterations: 0,
            iterations: Vec::with_capacity(steps),
            tally,
            verdict,
            done: 0,
            start,
            s: Summary {
                world: w.name.clone(),
                scheme: w.controller.scheme,
                solver: w.controller.solver,
                engine: w.sim.engine,
                controller: "qp".into(),
                joints: w.robot.movable_joints().map(|j| j.name.clone()).collect(),
                steps,
                dt: w.sim.dt,
                safety_margin: w.controller.params.safety_margin,
                duration: steps as f64 * w.sim.dt,
                collision_free: true,
                self_collision_free: true,
                task,
                min_clearance: Clearance {
                    overall: FAR,
                    per_obstacle: BTreeMap::new(),
                },
                ..Default::default()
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

    /// The world being run.
    pub fn world(&self) -> &'w World {
        self.world
    }

    /// The engine (for its shapes and kind).
    pub fn engine(&self) -> &dyn Engine {
        self.engine.as_ref()
    }

    /// The judge's truth: the engine's snapshot at the start, then after every step.
    pub fn truth(&self) -> &Truth {
        &self.last
    }

    /// The run with `controller` in the loop instead of the world's QP controller: it is
    /// given what the sensors report and the goal, and judged as the built-in one is.
    pub fn with_controller(mut self, controller: Box<dyn Controller + 'w>) -> Self {
        self.ctrl = controller;
        self
    }

    /// The control part of a step: the controller's command from what it sees (the
    /// measurement `latency_steps` ago, with sensing noise) and the task at the present
    /// time. Moves nothing.
    pub fn control(&mut self) -> RateCommand {
        // The goal runs on the controller's own clock: the present.
        let view = self.sensed.front().unwrap_or(&self.last.exact);
        let goal = self.goal(self.last.exact.time);
        let t = Instant::now();
        let c = self.ctrl.command(view, &goal);
        self.control_times.push(t.elapsed().as_secs_f64());
        c
    }

    /// The physics part: sends `command` to the motors, advances the engine, measures,
    /// and judges the result on the simulated bodies (tracking, clearance, contact).
    pub fn apply(&mut self, command: RateCommand) -> StepRecord {
        let (w, robot) = (self.world, &self.world.robot);
        self.engine.set_joint_rate_targets(&command.rates);
        self.engine.advance();
        let t = Instant::now();
        let measured = self.engine.measure(w.controller.params.measuring_range());
        self.measure_times.push(t.elapsed().as_secs_f64());
        if let Some(what) = measured.non_finite() {
            // The run stops here; the step is not counted, and nothing non-finite
            // enters the figures (the record repeats the last finite state).
            self.s.status = RunStatus::Diverged;
            self.s.collision_free = false;
            self.s.divergence = Some(Divergence {
                time: measured.exact.time,
                what,
            });
            return self.record_of_last(command);
        }
        if self.sensed.pop_front().is_some() {
            self.sensed
                .push_back(self.world.sensing.corrupt(&measured.exact, &mut self.noise));
        }
        self.last = measured;
        self.done += 1;
        let goal = self.goal(self.last.exact.time);
        let s = &mut self.s;
        match command.report.status {
            Status::Solved | Status::NoQp => {}
            Status::Infeasible => s.infeasible_steps += 1,
            Status::NotConverged => s.not_converged_steps += 1,
            Status::NotBuilt => s.not_built_steps += 1,
        }
        s.rejected_answers += command.rejected;
        match command.safe_action {
            SafeAction::None => {}
            SafeAction::Track => s.track_steps += 1,
            SafeAction::Avoid => s.avoid_steps += 1,
            SafeAction::Relax => s.relax_steps += 1,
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
        let truth = &self.last;
        let m = &truth.exact;
        let time = m.time;
        let actual = m.tool_position(robot);
        let desired = goal.position;
        let err = (desired - actual).norm();
        let mut orientation_error = 0.0;
        if let Some((rd, _)) = goal.orientation {
            let e = rotation_error(&rd, &m.link_poses[robot.tip()].rotation).norm();
            self.max_orientation_error = self.max_orientation_error.max(e);
            orientation_error = e;
        }
        s.max_tracking_error = s.max_tracking_error.max(err);
        s.final_tracking_error = err;
        self.sum_sq += err * err;
        let clear = clearances(self.engine.shapes(), truth);
        if let Some(t) = truth.touches.first() {
            s.contact_steps += 1;
            s.collision_free = false;
            s.first_contact.get_or_insert_with(|| Contact {
                time,
                link: robot.links[t.link].name.clone(),
                shape: t.shape,
                shape_name: shape_label(robot, t.link, t.shape),
                obstacle: w.obstacles[t.obstacle].name.clone(),
                depth: t.depth,
                force: t.force,
            });
        }
        for t in &truth.touches {
            s.max_penetration = s.max_penetration.max(t.depth);
        }
        if let Some(t) = truth.self_touches.first() {
            s.self_contact_steps += 1;
            s.self_collision_free = false;
            s.first_self_contact.get_or_insert_with(|| SelfContact {
                time,
                link: robot.links[t.link].name.clone(),
                shape_name: shape_label(robot, t.link, t.shape),
                other: robot.links[t.other].name.clone(),
                other_shape_name: shape_label(robot, t.other, t.other_shape),
                depth: t.depth,
            });
        }
        self.min_self_clearance = self.min_self_clearance.min(m.self_clearance());
        let contacts = contacts_of(truth);
        for (lo, c) in self.per_obstacle.iter_mut().zip(&clear) {
            *lo = lo.min(*c);
        }
        let closest = guarded_closest(w, &clear, m);
        self.verdict.step(time, err, orientation_error, closest);
        let metrics = self.tally.step(&command, m);
        StepRecord {
            time,
            command,
            desired,
            actual,
            tracking_error: err,
            orientation_error,
            clearance: clear,
            contacts,
            metrics,
        }
    }

    /// The record of the start, before any step (trace.csv's t = 0 row): the first
    /// measurement, judged as every step is, under the motors' targets before the first
    /// command — zero, as both engines start their motors at rest — with no solve.
    pub fn start_record(&self) -> StepRecord {
        let n = self.world.robot.dof();
        self.record_of_last(RateCommand {
            rates: vec![0.0; n],
            report: SolveReport::without_solve(Status::Solved),
            fallback: None,
            objective: 0.0,
            safe_action: SafeAction::None,
            rejected: 0,
            critical_points: Vec::new(),
        })
    }

    /// The record of the last measurement under `command`, with no step to judge: the
    /// tracking error, clearances and contacts of that state, no row switch, no jump,
    /// and the rate error of `command` against the measured rates.
    fn record_of_last(&self, command: RateCommand) -> StepRecord {
        let truth = &self.last;
        let m = &truth.exact;
        let actual = m.tool_position(&self.world.robot);
        let desired = self.goal(m.time).position;
        let contacts = contacts_of(truth);
        let n = command.rates.len().max(1) as f64;
        let sq: f64 = command
            .rates
            .iter()
            .zip(&m.joint_rates)
            .map(|(c, v)| (c - v).powi(2))
            .sum();
        StepRecord {
            time: m.time,
            desired,
            actual,
            tracking_error: (desired - actual).norm(),
            orientation_error: 0.0,
            clearance: clearances(self.engine.shapes(), truth),
            contacts,
            metrics: StepMetrics {
                row_switch: false,
                joint_acceleration: 0.0,
                rate_error: (sq / n).sqrt(),
                saturated: false,
            },
            command,
        }
    }

    /// What the controller sees at its next step: the snapshot of `latency_steps` steps
    /// ago, with the sensing noise.
    pub fn sensed(&self) -> &Sensed {
        self.sensed.front().unwrap_or(&self.last.exact)
    }

    /// The world's goal at `t`, from the tool's measured start pose.
    fn goal(&self, t: f64) -> Goal {
        Goal::at(
            &self.world.task,
            &self.world.orientation,
            &self.start_pose,
            t,
        )
    }

    /// One whole step: [`Runner::control`] then [`Runner::apply`].
    pub fn step(&mut self) -> StepRecord {
        let c = self.control();
        self.apply(c)
    }

    /// The summary of the steps taken, with the world's expectations checked.
    pub fn finish(self) -> Summary {
        let mut s = self.s;
        s.controller = self.ctrl.name().to_string();
        let n = self.done.max(1) as f64;
        s.steps = self.done;
        s.duration = self.done as f64 * self.world.sim.dt;
        s.rms_tracking_error = (self.sum_sq / n).sqrt();
        s.mean_objective /= n;
        s.mean_iterations /= n;
        let mut its = self.iterations;
        its.sort_unstable();
        s.p99_iterations = quantile(&its, 0.99).unwrap_or(0);
        if s.fallback_steps > 0 {
            s.fallback_mean_iterations = self.fallback_iterations as f64 / s.fallback_steps as f64;
        }
        for (o, m) in self.world.obstacles.iter().zip(&self.per_obstacle) {
            s.min_clearance.per_obstacle.insert(o.name.clone(), *m);
        }
        s.min_clearance.overall = self.per_obstacle.iter().copied().fold(FAR, f64::min);
        s.wall_time = self.start.elapsed().as_secs_f64();
        s.realtime_factor = s.duration / s.wall_time.max(1e-9);
        s.hardest_steps = self.tally.finish(s.duration);
        s.control_time_us = ControlTime::of(self.control_times);
        s.measure_time_us = ControlTime::of(self.measure_times);
        s.min_self_clearance = (self.min_self_clearance < FAR).then_some(self.min_self_clearance);
        s.max_orientation_error =
            (self.world.orientation != Orientation::Free).then_some(self.max_orientation_error);
        let diverged = s.divergence.is_some();
        s.task = self.verdict.finish(diverged);
        s.first_engaged = self.verdict.first_engaged;
        s.engaged = s.first_engaged.is_some();
        s.outcome = Outcome::of(
            diverged,
            s.collision_free,
            s.self_collision_free,
            s.engaged,
            s.task.kept,
        );
        s.expectations = expectations(&self.world.expect, &s);
        s
    }
}

/// The closest guarded pair's clearance [m] in `m`: the closest obstacle (`clear`, one
/// per obstacle), and the closest self pair when self-collision is guarded.
fn guarded_closest(w: &World, clear: &[f64], m: &Sensed) -> f64 {
    let obstacles = clear.iter().copied().fold(FAR, f64::min);
    if w.controller.self_collision {
        obstacles.min(m.self_clearance())
    } else {
        obstacles
    }
}

/// The touching (link, obstacle) pairs of a measurement, sorted, each once (however
/// many of the link's shapes touch).
fn contacts_of(m: &Truth) -> Vec<(usize, usize)> {
    let mut contacts: Vec<(usize, usize)> =
        m.touches.iter().map(|t| (t.link, t.obstacle)).collect();
    contacts.sort_unstable();
    contacts.dedup();
    contacts
}
