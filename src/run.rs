//! A whole scenario: the control loop in physics, judged on the simulated bodies.
//! Produces a [`Summary`] and, optionally, a per-step CSV trace.

use crate::control::{Command, Controller, FAR, PairDistance, SafeAction, measure};
use crate::playback::Playback;
use crate::sim::Simulation;
use crate::solver::Status;
use crate::world::World;
use nalgebra::Point3;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::time::Instant;

/// The first arm–obstacle contact.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct Contact {
    /// Simulated time [s].
    pub time: f64,
    /// Link name.
    pub link: String,
    /// Obstacle name.
    pub obstacle: String,
    /// Penetration depth [m] (≥ 0; 0 when the solver held the shapes apart).
    pub depth: f64,
    /// Contact force Rapier applied in that step [N] (0 when only the signed distance
    /// showed the touch).
    pub force: f64,
}

/// Smallest clearance overall and per obstacle [m].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Clearance {
    /// Over all obstacles.
    pub overall: f64,
    /// Per obstacle name.
    pub per_obstacle: BTreeMap<String, f64>,
}

/// One `[expect]` entry and whether it held.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Expectation {
    /// Which expectation.
    pub name: String,
    /// The bound or value expected.
    pub expected: f64,
    /// What the run showed.
    pub actual: f64,
    /// Whether it held.
    pub pass: bool,
}

/// What a run showed, measured on the simulated bodies.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// World name.
    pub world: String,
    /// Scheme used.
    pub scheme: String,
    /// Solver used.
    pub solver: String,
    /// Steps simulated.
    pub steps: usize,
    /// Time step [s].
    pub dt: f64,
    /// Safety margin of the controller [m].
    pub safety_margin: f64,
    /// Simulated time [s].
    pub duration: f64,
    /// No contact at any step.
    pub collision_free: bool,
    /// The first contact, if any.
    pub first_contact: Option<Contact>,
    /// Steps with a contact.
    pub contact_steps: usize,
    /// Deepest penetration [m].
    pub max_penetration: f64,
    /// Largest |rd − re| [m].
    pub max_tracking_error: f64,
    /// RMS of |rd − re| [m].
    pub rms_tracking_error: f64,
    /// Smallest clearances [m].
    pub min_clearance: Clearance,
    /// Steps whose QP was infeasible.
    pub infeasible_steps: usize,
    /// Steps whose solver did not converge.
    pub not_converged_steps: usize,
    /// Steps that fell back to avoidance only.
    pub avoid_steps: usize,
    /// Steps that held still.
    pub hold_steps: usize,
    /// Largest ½‖θ̇‖² commanded.
    pub max_objective: f64,
    /// Mean ½‖θ̇‖² commanded.
    pub mean_objective: f64,
    /// Mean solver iterations per step.
    pub mean_iterations: f64,
    /// Most solver iterations in one step.
    pub max_iterations: usize,
    /// Wall-clock time of the run [s].
    pub wall_time: f64,
    /// Simulated time / wall time.
    pub realtime_factor: f64,
    /// Each `[expect]` entry.
    pub expectations: Vec<Expectation>,
}

impl Summary {
    /// True when every expectation held.
    pub fn passed(&self) -> bool {
        self.expectations.iter().all(|e| e.pass)
    }
}

fn header(w: &World) -> String {
    let n = w.robot.dof();
    let mut h = vec!["time".to_string()];
    for prefix in ["q", "qdot", "qdot_cmd"] {
        h.extend((0..n).map(|k| format!("{prefix}{k}")));
    }
    for p in ["rd", "re"] {
        h.extend(["x", "y", "z"].iter().map(|a| format!("{p}_{a}")));
    }
    h.push("tracking_error".into());
    h.extend(w.obstacles.iter().map(|o| format!("clearance_{}", o.name)));
    h.extend(
        [
            "objective",
            "iterations",
            "status",
            "safe_action",
            "critical_points",
        ]
        .map(String::from),
    );
    h.join(",")
}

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
}

/// A world being run step by step: the simulation, the controller, and the running
/// statistics that become the [`Summary`].
pub struct Runner<'w> {
    world: &'w World,
    sim: Simulation,
    ctrl: Controller,
    r0: Point3<f64>,
    pairs: Vec<PairDistance>,
    per_obstacle: Vec<f64>,
    sum_sq: f64,
    done: usize,
    start: Instant,
    s: Summary,
}

impl<'w> Runner<'w> {
    /// Builds the simulation and controller; no step taken yet.
    pub fn new(w: &'w World) -> Self {
        let start = Instant::now();
        let sim = Simulation::new(w);
        let ctrl = Controller::new(&w.controller, &w.robot, w.sim.dt);
        let r0 = Point3::from(sim.link_pose(w.robot.tip()).translation.vector);
        let steps = (w.sim.duration / w.sim.dt).round() as usize;
        let pairs = measure(&w.robot, &sim, w.controller.params.safety_margin);
        Runner {
            world: w,
            sim,
            ctrl,
            r0,
            pairs,
            per_obstacle: vec![FAR; w.obstacles.len()],
            sum_sq: 0.0,
            done: 0,
            start,
            s: Summary {
                world: w.name.clone(),
                scheme: w.controller.scheme.to_string(),
                solver: w.controller.solver.to_string(),
                steps,
                dt: w.sim.dt,
                safety_margin: w.controller.params.safety_margin,
                duration: steps as f64 * w.sim.dt,
                collision_free: true,
                first_contact: None,
                contact_steps: 0,
                max_penetration: 0.0,
                max_tracking_error: 0.0,
                rms_tracking_error: 0.0,
                min_clearance: Clearance {
                    overall: FAR,
                    per_obstacle: BTreeMap::new(),
                },
                infeasible_steps: 0,
                not_converged_steps: 0,
                avoid_steps: 0,
                hold_steps: 0,
                max_objective: 0.0,
                mean_objective: 0.0,
                mean_iterations: 0.0,
                max_iterations: 0,
                wall_time: 0.0,
                realtime_factor: 0.0,
                expectations: Vec::new(),
            },
        }
    }

    /// True once the world's duration has been simulated.
    pub fn finished(&self) -> bool {
        self.done >= self.s.steps
    }

    /// The simulation (for reading joint states).
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The control part of a step: critical points from the last measurement, the
    /// QP, the solve. Does not move anything.
    pub fn control(&mut self) -> Command {
        let robot = &self.world.robot;
        let t = self.sim.time();
        let q = self.sim.joint_positions();
        let re = Point3::from(self.sim.link_pose(robot.tip()).translation.vector);
        let desired = self.world.task.desired(&self.r0, t);
        self.ctrl
            .step(robot, &self.sim, &q, &re, desired, &self.pairs)
    }

    /// The physics part: sends `command` to the motors, steps, and judges the result
    /// on the simulated bodies (tracking, clearance, contact).
    pub fn advance(&mut self, command: Command) -> StepRecord {
        let (w, robot) = (self.world, &self.world.robot);
        let s = &mut self.s;
        self.sim.set_joint_rate_targets(&command.rates);
        self.sim.step();
        self.done += 1;
        match command.report.status {
            Status::Solved => {}
            Status::Infeasible => s.infeasible_steps += 1,
            Status::NotConverged => s.not_converged_steps += 1,
        }
        match command.safe_action {
            SafeAction::None => {}
            SafeAction::Avoid => s.avoid_steps += 1,
            SafeAction::Hold => s.hold_steps += 1,
        }
        s.max_objective = s.max_objective.max(command.objective);
        s.mean_objective += command.objective;
        s.mean_iterations += command.report.iterations as f64;
        s.max_iterations = s.max_iterations.max(command.report.iterations);
        let time = self.sim.time();
        let actual = Point3::from(self.sim.link_pose(robot.tip()).translation.vector);
        let (desired, _) = w.task.desired(&self.r0, time);
        let err = (desired - actual).norm();
        s.max_tracking_error = s.max_tracking_error.max(err);
        self.sum_sq += err * err;
        self.pairs = measure(robot, &self.sim, w.controller.params.safety_margin);
        let mut clear = vec![FAR; w.obstacles.len()];
        for pd in &self.pairs {
            clear[pd.obstacle] = clear[pd.obstacle].min(pd.proximity.distance);
        }
        // A touch: signed distance ≤ 0, or a contact that carried force. One entry per
        // (link, obstacle): (link, obstacle, depth, force).
        let mut touches: Vec<(usize, usize, f64, f64)> = self
            .pairs
            .iter()
            .filter(|pd| pd.proximity.distance <= 0.0)
            .map(|pd| (pd.link, pd.obstacle, -pd.proximity.distance, 0.0))
            .collect();
        for f in self.sim.contact_forces() {
            match touches
                .iter_mut()
                .find(|c| c.0 == f.link && c.1 == f.obstacle)
            {
                Some(c) => c.3 = f.force,
                None => touches.push((f.link, f.obstacle, 0.0, f.force)),
            }
        }
        if let Some(&(link, obstacle, depth, force)) = touches.first() {
            s.contact_steps += 1;
            s.collision_free = false;
            s.first_contact.get_or_insert_with(|| Contact {
                time,
                link: robot.links[link].name.clone(),
                obstacle: w.obstacles[obstacle].name.clone(),
                depth,
                force,
            });
        }
        for c in &touches {
            s.max_penetration = s.max_penetration.max(c.2);
        }
        let mut contacts: Vec<(usize, usize)> = touches.iter().map(|c| (c.0, c.1)).collect();
        contacts.sort_unstable();
        for (m, c) in self.per_obstacle.iter_mut().zip(&clear) {
            *m = m.min(*c);
        }
        StepRecord {
            time,
            command,
            desired,
            actual,
            tracking_error: err,
            clearance: clear,
            contacts,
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
        for (o, m) in self.world.obstacles.iter().zip(&self.per_obstacle) {
            s.min_clearance.per_obstacle.insert(o.name.clone(), *m);
        }
        s.min_clearance.overall = self.per_obstacle.iter().copied().fold(FAR, f64::min);
        s.wall_time = self.start.elapsed().as_secs_f64();
        s.realtime_factor = s.duration / s.wall_time.max(1e-9);
        s.expectations = expectations(&self.world.expect, &s);
        s
    }
}

fn expectations(e: &crate::world::Expect, s: &Summary) -> Vec<Expectation> {
    let mut out = Vec::new();
    if let Some(cf) = e.collision_free {
        out.push(Expectation {
            name: "collision_free".into(),
            expected: f64::from(u8::from(cf)),
            actual: f64::from(u8::from(s.collision_free)),
            pass: cf == s.collision_free,
        });
    }
    if let Some(m) = e.max_tracking_error {
        out.push(Expectation {
            name: "max_tracking_error".into(),
            expected: m,
            actual: s.max_tracking_error,
            pass: s.max_tracking_error <= m,
        });
    }
    if let Some(m) = e.min_clearance {
        out.push(Expectation {
            name: "min_clearance".into(),
            expected: m,
            actual: s.min_clearance.overall,
            pass: s.min_clearance.overall >= m,
        });
    }
    out
}

/// Runs the world; writes one CSV row per step to `trace` when given.
pub fn run(w: &World, trace: Option<&mut dyn Write>) -> std::io::Result<Summary> {
    Ok(run_recorded(w, trace, false)?.0)
}

/// Runs the world, writing the trace when given, and recording the playback when asked.
pub fn run_recorded(
    w: &World,
    mut trace: Option<&mut dyn Write>,
    record: bool,
) -> std::io::Result<(Summary, Option<Playback>)> {
    let mut runner = Runner::new(w);
    if let Some(t) = trace.as_mut() {
        writeln!(t, "{}", header(w))?;
    }
    let mut playback = record.then(|| Playback::new(w, runner.sim()));
    let mut line = String::new();
    while !runner.finished() {
        let r = runner.step();
        if let Some(tr) = trace.as_mut() {
            trace_row(&mut line, &r, runner.sim());
            writeln!(tr, "{line}")?;
        }
        if let Some(p) = playback.as_mut() {
            p.record(runner.sim(), &r);
        }
    }
    Ok((runner.finish(), playback))
}

/// Runs the world and writes `dir/trace.csv`, `dir/summary.json` and
/// `dir/playback.json` (creating `dir`).
pub fn run_to_dir(w: &World, dir: &std::path::Path) -> std::io::Result<Summary> {
    let named = |e: std::io::Error, what: &std::path::Path| {
        std::io::Error::new(e.kind(), format!("{}: {e}", what.display()))
    };
    std::fs::create_dir_all(dir).map_err(|e| named(e, dir))?;
    let trace_path = dir.join("trace.csv");
    let file = std::fs::File::create(&trace_path).map_err(|e| named(e, &trace_path))?;
    let mut trace = std::io::BufWriter::new(file);
    let (s, playback) = run_recorded(w, Some(&mut trace), true)?;
    trace.flush().map_err(|e| named(e, &trace_path))?;
    let playback_path = dir.join("playback.json");
    let json = serde_json::to_string(&playback).map_err(std::io::Error::other)?;
    std::fs::write(&playback_path, json).map_err(|e| named(e, &playback_path))?;
    let json = serde_json::to_string_pretty(&s).map_err(std::io::Error::other)?;
    let summary_path = dir.join("summary.json");
    std::fs::write(&summary_path, json + "\n").map_err(|e| named(e, &summary_path))?;
    Ok(s)
}

/// Formats one trace row (columns as in [`header`]) into `line`.
fn trace_row(line: &mut String, r: &StepRecord, sim: &Simulation) {
    use std::fmt::Write as _;
    line.clear();
    let _ = write!(line, "{:.6}", r.time);
    for v in sim.joint_positions() {
        let _ = write!(line, ",{v:.9}");
    }
    for v in sim.joint_rates().iter().chain(&r.command.rates) {
        let _ = write!(line, ",{v:.9}");
    }
    for v in r.desired.iter().chain(r.actual.iter()) {
        let _ = write!(line, ",{v:.9}");
    }
    let _ = write!(line, ",{:.9e}", r.tracking_error);
    for v in &r.clearance {
        let _ = write!(line, ",{v:.9}");
    }
    let c = &r.command;
    let _ = write!(
        line,
        ",{:.9e},{},{},{},{}",
        c.objective,
        c.report.iterations,
        c.report.status,
        format!("{:?}", c.safe_action).to_lowercase(),
        c.critical_points.len()
    );
}
