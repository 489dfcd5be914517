//! A whole scenario: the control loop in physics, judged on the simulated bodies.
//! Produces a [`Summary`] and, optionally, a per-step CSV trace.

use crate::control::{Controller, FAR, SafeAction, measure};
use crate::sim::Simulation;
use crate::solver::Status;
use crate::world::World;
use nalgebra::Point3;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::time::Instant;

/// The first arm–obstacle contact.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Contact {
    /// Simulated time [s].
    pub time: f64,
    /// Link name.
    pub link: String,
    /// Obstacle name.
    pub obstacle: String,
    /// Penetration depth [m] (≥ 0).
    pub depth: f64,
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

/// Runs the world; writes one CSV row per step to `trace` when given.
pub fn run(w: &World, mut trace: Option<&mut dyn Write>) -> std::io::Result<Summary> {
    let start = Instant::now();
    let robot = &w.robot;
    let mut sim = Simulation::new(w);
    let mut ctrl = Controller::new(&w.controller, w.sim.dt);
    let tip = robot.tip();
    let r0 = Point3::from(sim.link_pose(tip).translation.vector);
    let steps = (w.sim.duration / w.sim.dt).round() as usize;
    let nobs = w.obstacles.len();
    let mut per_obstacle = vec![FAR; nobs];
    let mut s = Summary {
        world: w.name.clone(),
        scheme: w.controller.scheme.to_string(),
        solver: w.controller.solver.to_string(),
        steps,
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
    };
    if let Some(t) = trace.as_mut() {
        writeln!(t, "{}", header(w))?;
    }
    let mut pairs = measure(robot, &sim);
    let mut sum_sq = 0.0;
    for _ in 0..steps {
        let t = sim.time();
        let q = sim.joint_positions();
        let re = Point3::from(sim.link_pose(tip).translation.vector);
        let desired = w.task.desired(&r0, t);
        let cmd = ctrl.step(robot, &sim, &q, &re, desired, &pairs);
        sim.set_joint_rate_targets(&cmd.rates);
        sim.step();
        match cmd.report.status {
            Status::Solved => {}
            Status::Infeasible => s.infeasible_steps += 1,
            Status::NotConverged => s.not_converged_steps += 1,
        }
        match cmd.safe_action {
            SafeAction::None => {}
            SafeAction::Avoid => s.avoid_steps += 1,
            SafeAction::Hold => s.hold_steps += 1,
        }
        s.max_objective = s.max_objective.max(cmd.objective);
        s.mean_objective += cmd.objective;
        s.mean_iterations += cmd.report.iterations as f64;
        s.max_iterations = s.max_iterations.max(cmd.report.iterations);
        // judge on the simulated bodies after the step
        let t1 = sim.time();
        let re1 = Point3::from(sim.link_pose(tip).translation.vector);
        let (rd1, _) = w.task.desired(&r0, t1);
        let err = (rd1 - re1).norm();
        s.max_tracking_error = s.max_tracking_error.max(err);
        sum_sq += err * err;
        pairs = measure(robot, &sim);
        let mut clear = vec![FAR; nobs];
        let mut touching = false;
        for pd in &pairs {
            let d = pd.proximity.distance;
            clear[pd.obstacle] = clear[pd.obstacle].min(d);
            if d <= 0.0 {
                touching = true;
                s.max_penetration = s.max_penetration.max(-d);
                if s.first_contact.is_none() {
                    s.first_contact = Some(Contact {
                        time: t1,
                        link: robot.links[pd.link].name.clone(),
                        obstacle: w.obstacles[pd.obstacle].name.clone(),
                        depth: -d,
                    });
                }
            }
        }
        if touching {
            s.contact_steps += 1;
            s.collision_free = false;
        }
        for j in 0..nobs {
            per_obstacle[j] = per_obstacle[j].min(clear[j]);
        }
        if let Some(tr) = trace.as_mut() {
            let qd = sim.joint_rates();
            let mut row = vec![format!("{t1:.6}")];
            row.extend(sim.joint_positions().iter().map(|v| format!("{v:.9}")));
            row.extend(qd.iter().map(|v| format!("{v:.9}")));
            row.extend(cmd.rates.iter().map(|v| format!("{v:.9}")));
            row.extend(rd1.iter().chain(re1.iter()).map(|v| format!("{v:.9}")));
            row.push(format!("{err:.9e}"));
            row.extend(clear.iter().map(|v| format!("{v:.9}")));
            row.push(format!("{:.9e}", cmd.objective));
            row.push(cmd.report.iterations.to_string());
            row.push(cmd.report.status.to_string());
            row.push(format!("{:?}", cmd.safe_action).to_lowercase());
            row.push(cmd.critical_points.len().to_string());
            writeln!(tr, "{}", row.join(","))?;
        }
    }
    let n = steps.max(1) as f64;
    s.rms_tracking_error = (sum_sq / n).sqrt();
    s.mean_objective /= n;
    s.mean_iterations /= n;
    for (j, o) in w.obstacles.iter().enumerate() {
        s.min_clearance
            .per_obstacle
            .insert(o.name.clone(), per_obstacle[j]);
    }
    s.min_clearance.overall = per_obstacle.iter().copied().fold(FAR, f64::min);
    s.wall_time = start.elapsed().as_secs_f64();
    s.realtime_factor = s.duration / s.wall_time.max(1e-9);
    let e = &w.expect;
    if let Some(cf) = e.collision_free {
        s.expectations.push(Expectation {
            name: "collision_free".into(),
            expected: f64::from(u8::from(cf)),
            actual: f64::from(u8::from(s.collision_free)),
            pass: cf == s.collision_free,
        });
    }
    if let Some(m) = e.max_tracking_error {
        s.expectations.push(Expectation {
            name: "max_tracking_error".into(),
            expected: m,
            actual: s.max_tracking_error,
            pass: s.max_tracking_error <= m,
        });
    }
    if let Some(m) = e.min_clearance {
        s.expectations.push(Expectation {
            name: "min_clearance".into(),
            expected: m,
            actual: s.min_clearance.overall,
            pass: s.min_clearance.overall >= m,
        });
    }
    Ok(s)
}
