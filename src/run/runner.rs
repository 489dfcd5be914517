//! A world run step by step: the engine, the controller, and the running statistics
//! that become the [`Summary`]. Every figure comes from the engine's measurement.

use super::metrics::{StepMetrics, Tally};
use super::quantile;
use super::summary::{
    Clearance, Contact, ControlTime, Divergence, EnvironmentClearance, RunStatus, SelfContact,
    Summary, expectations,
};
use super::verdict::{Outcome, VerdictTally};
use crate::control::{Controller, FAR, QpController, RateCommand, SafeAction, Sensed};
use crate::physics::{Engine, SteerError, Truth, closest_links, shape_label};
use crate::solver::{SolveReport, Status};
use crate::trajectory::{Goal, Orientation, rotation_error};
use crate::world::World;
use nalgebra::{Isometry3, Point3, Vector3};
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
    /// Clearance per body at `time` \[m\] (capped at [`FAR`]): each obstacle, then each
    /// environment body ([`World::bodies`]).
    pub clearance: Vec<f64>,
    /// Touching (link, body) index pairs at `time` (bodies as in [`World::bodies`]).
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
///     // one clearance per obstacle, then per environment body (this world has none)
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
    /// Smallest clearance of each body of [`World::bodies`] so far, with its link.
    per_obstacle: Vec<(f64, Option<usize>)>,
    sum_sq: f64,
    fallback_iterations: usize,
    iterations: Vec<usize>,
    tally: Tally,
    verdict: VerdictTally,
    done: usize,
    /// True once a step took the caller's rates ([`Runner::step_with`]).
    stepped_by_caller: bool,
    /// The caller's goal ([`Runner::set_goal`]) and the time it was set \[s\].
    set_goal: Option<(f64, Goal)>,
    start: Instant,
    s: Summary,
}

/// Why [`Runner::set_goal`] refused a goal: nothing was changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum GoalError {
    /// A position, velocity or orientation value is NaN or infinite.
    #[error("the goal's position, velocity and orientation must be finite numbers")]
    NonFinite,
}

/// Why [`Runner::step_with`] refused the caller's rates: nothing was advanced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RatesError {
    /// Not one rate per movable joint.
    #[error("expected {expected} joint rates (one per movable joint), got {got}")]
    Length {
        /// The arm's degrees of freedom.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A rate is NaN or infinite.
    #[error("joint rate {joint} is {value}, not a finite number")]
    NonFinite {
        /// Its index in the joint vector.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// The world's duration was simulated already, or the run diverged.
    #[error("the run is finished ({done} steps taken); no step is left")]
    Finished {
        /// The steps taken.
        done: usize,
    },
}

/// The rates' problem for an arm of `dof` joints: `None` when there is one finite rate a
/// joint.
pub fn rates_problem(rates: &[f64], dof: usize) -> Option<RatesError> {
    if rates.len() != dof {
        return Some(RatesError::Length {
            expected: dof,
            got: rates.len(),
        });
    }
    rates
        .iter()
        .position(|v| !v.is_finite())
        .map(|joint| RatesError::NonFinite {
            joint,
            value: rates[joint],
        })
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
        Self::with_engine(w, w.engine())
    }

    /// As [`Runner::new`], on an engine of the caller's (built for `w`'s robot, initial
    /// joints and bodies, [`World::bodies`]).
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
        let per_obstacle = closest_links(engine.shapes(), &last);
        let min_self_clearance = last.exact.self_clearance();
        let judge = w.judge;
        let mut verdict = VerdictTally::new(
            judge.engaged_within(w.controller.params.safety_margin),
            judge,
            w.orientation != Orientation::Free,
            w.sim.dt,
        );
        let start_clear: Vec<f64> = per_obstacle.iter().map(|c| c.0).collect();
        verdict.engaged(0.0, guarded_closest(w, &start_clear, &last.exact));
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
            stepped_by_caller: false,
            set_goal: None,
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
                ignored_pairs: w
                    .ignore
                    .iter()
                    .map(|(l, b)| [l.clone(), b.clone()])
                    .collect(),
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
        let closest = closest_links(self.engine.shapes(), truth);
        let clear: Vec<f64> = closest.iter().map(|c| c.0).collect();
        if let Some(t) = truth.touches.first() {
            s.contact_steps += 1;
            s.collision_free = false;
            s.first_contact.get_or_insert_with(|| Contact {
                time,
                link: robot.links[t.link].name.clone(),
                shape: t.shape,
                shape_name: shape_label(robot, t.link, t.shape),
                obstacle: w.body_name(t.obstacle).to_string(),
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
        for (lo, c) in self.per_obstacle.iter_mut().zip(closest) {
            if c.0 < lo.0 {
                *lo = c;
            }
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
            clearance: closest_links(self.engine.shapes(), truth)
                .into_iter()
                .map(|c| c.0)
                .collect(),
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
        if let Some((t0, g)) = &self.set_goal {
            return Goal {
                position: g.position + g.velocity * (t - t0),
                ..*g
            };
        }
        Goal::at(
            &self.world.task,
            &self.world.orientation,
            &self.start_pose,
            t,
        )
    }

    /// From the present time on, the task's goal is `goal`'s position moving on at its
    /// velocity (rd = position + velocity·(t − now)) and its orientation held (R_d as
    /// given, ω_d taken as 0): the controller is given it and the judge measures
    /// tracking against it. The summary says the run was steered. Refused, nothing
    /// changed, when a value is not finite.
    pub fn set_goal(&mut self, goal: Goal) -> Result<(), GoalError> {
        let finite = goal
            .position
            .iter()
            .chain(goal.velocity.iter())
            .all(|v| v.is_finite())
            && goal
                .orientation
                .as_ref()
                .is_none_or(|(r, _)| r.coords.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(GoalError::NonFinite);
        }
        let goal = Goal {
            orientation: goal.orientation.map(|(r, _)| (r, Vector3::zeros())),
            ..goal
        };
        self.set_goal = Some((self.last.exact.time, goal));
        self.s.steered = true;
        Ok(())
    }

    /// Steers kinematic obstacle `index` ([`Engine::steer_obstacle`]): from the present
    /// time on it moves at `velocity` [m/s] from `position` \[m\], seen there by the next
    /// measurement (the present one, and what the controller is shown now, stay as
    /// measured). The summary says the run was steered.
    pub fn steer_obstacle(
        &mut self,
        index: usize,
        position: Point3<f64>,
        velocity: Vector3<f64>,
    ) -> Result<(), SteerError> {
        // The engine's bodies are the obstacles, then the environment (fixed).
        let count = self.world.obstacles.len();
        if index >= count {
            return Err(SteerError::NoSuch { index, count });
        }
        self.engine.steer_obstacle(index, position, velocity)?;
        self.s.steered = true;
        Ok(())
    }

    /// The task's goal at the present time: what [`Runner::control`] gives the controller
    /// with [`Runner::sensed`].
    pub fn goal_now(&self) -> Goal {
        self.goal(self.last.exact.time)
    }

    /// One step with the caller's joint rates in place of the controller's command: the
    /// caller is the controller (it reads [`Runner::sensed`] and [`Runner::goal_now`]),
    /// and the step is judged as every step is. Refused, with nothing advanced, when the
    /// rates are not one finite number a movable joint or the run is finished. The
    /// command counts as one without a QP ([`RateCommand::rates`]), and the summary names
    /// the controller "external".
    ///
    /// ```
    /// use clearance::{Runner, World};
    ///
    /// let world = World::load_with("worlds/crossing.toml", &["sim.duration=0.1".into()])?;
    /// let mut runner = Runner::new(&world);
    /// assert!(runner.step_with(vec![0.0; 3]).is_err()); // the PA10 has 7 joints
    /// while !runner.finished() {
    ///     let hold = vec![0.0; runner.sensed().joint_rates.len()];
    ///     runner.step_with(hold).unwrap();
    /// }
    /// assert_eq!(runner.finish().controller, "external");
    /// # Ok::<(), clearance::WorldError>(())
    /// ```
    pub fn step_with(&mut self, rates: Vec<f64>) -> Result<StepRecord, RatesError> {
        if self.finished() {
            return Err(RatesError::Finished { done: self.done });
        }
        if let Some(e) = rates_problem(&rates, self.world.robot.dof()) {
            return Err(e);
        }
        self.stepped_by_caller = true;
        Ok(self.apply(RateCommand::rates(rates)))
    }

    /// One whole step: [`Runner::control`] then [`Runner::apply`].
    pub fn step(&mut self) -> StepRecord {
        let c = self.control();
        self.apply(c)
    }

    /// The summary of the steps taken, with the world's expectations checked.
    pub fn finish(self) -> Summary {
        let mut s = self.s;
        s.controller = if self.stepped_by_caller {
            "external".to_string()
        } else {
            self.ctrl.name().to_string()
        };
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
        let w = self.world;
        let n = w.obstacles.len();
        for (o, m) in w.obstacles.iter().zip(&self.per_obstacle) {
            s.min_clearance.per_obstacle.insert(o.name.clone(), m.0);
        }
        s.min_clearance.overall = self.per_obstacle[..n]
            .iter()
            .map(|c| c.0)
            .fold(FAR, f64::min);
        let mut env = EnvironmentClearance::default();
        for (e, m) in w.environment.iter().zip(&self.per_obstacle[n..]) {
            env.per_body.insert(e.name.clone(), m.0);
            if env.body.is_none() || m.0 < env.min_clearance {
                env.min_clearance = m.0;
                env.body = Some(e.name.clone());
                env.link = m.1.map(|l| w.robot.links[l].name.clone());
            }
        }
        s.environment = env;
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
/// per body; the environment bodies, which stay near the arm, engage no run), and the
/// closest self pair when self-collision is guarded.
fn guarded_closest(w: &World, clear: &[f64], m: &Sensed) -> f64 {
    let obstacles = clear[..w.obstacles.len()]
        .iter()
        .copied()
        .fold(FAR, f64::min);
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
