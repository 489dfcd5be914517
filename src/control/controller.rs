//! The controller: from one [`Measurement`] and the desired tool motion to the joint
//! rates sent to the motors.

use super::{ControllerSpec, Measurement};
use crate::robot::{JointLimits, Robot};
use crate::scheme::{CriticalPoint, JointRateBounds, StepInput, build_qp};
use crate::solver::{NetworkSettings, SolveReport, Solver, Status};
use nalgebra::{DVector, Point3, Unit, Vector3};
use serde::Serialize;

/// What the arm was told to do when the QP was not solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SafeAction {
    /// The QP was solved; its rates were used.
    None,
    /// Tracking dropped: the avoidance-only QP (obstacle rows and bounds) was solved.
    Avoid,
    /// Nothing was solvable: all joint rates zero.
    Hold,
}

impl SafeAction {
    /// The name in trace.csv and reports.
    pub fn name(self) -> &'static str {
        match self {
            SafeAction::None => "none",
            SafeAction::Avoid => "avoid",
            SafeAction::Hold => "hold",
        }
    }
}

impl std::fmt::Display for SafeAction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The result of one control step.
#[derive(Debug, Clone)]
pub struct Command {
    /// Joint-rate targets sent to the motors.
    pub rates: Vec<f64>,
    /// The main QP's report.
    pub report: SolveReport,
    /// The fallback QP's report, when the main QP was not solved.
    pub fallback: Option<SolveReport>,
    /// Objective ½‖θ̇‖² of the commanded rates.
    pub objective: f64,
    /// The fallback taken, if any.
    pub safe_action: SafeAction,
    /// Critical points that produced rows this step.
    pub critical_points: Vec<CriticalPoint>,
}

/// The report of a QP that could not be built: no solver ran.
fn not_built() -> SolveReport {
    SolveReport {
        status: Status::NotBuilt,
        iterations: 0,
        residual: f64::INFINITY,
        objective: 0.0,
    }
}

/// The controller: scheme, solver (whose state persists), and its settings.
pub struct Controller {
    spec: ControllerSpec,
    robot: Robot,
    solver: Box<dyn Solver>,
    fallback: Box<dyn Solver>,
    limits: Vec<JointLimits>,
    dt: f64,
}

impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Controller")
            .field("spec", &self.spec)
            .field("solver", &self.solver.name())
            .field("dt", &self.dt)
            .finish_non_exhaustive()
    }
}

impl Controller {
    /// A controller for `robot` (its joint limits bound the rates) and time step `dt`.
    /// The networks get dt/ε Euler steps (τ = 1 each) per control period: the network
    /// time the analog circuit would have had.
    pub fn new(spec: &ControllerSpec, robot: &Robot, dt: f64) -> Self {
        let settings = NetworkSettings {
            max_iterations: ((dt / spec.epsilon).ceil() as usize).clamp(50, 100_000),
            ..NetworkSettings::default()
        };
        Controller {
            spec: spec.clone(),
            robot: robot.clone(),
            solver: spec.solver.build(settings),
            fallback: spec.solver.build(settings),
            limits: robot.limits(),
            dt,
        }
    }

    /// Joint rates from one measurement and the desired tool position and velocity
    /// (ṙe = ṙd + K(rd − re)); the critical points are the measured pairs inside the
    /// safety margin on the checked links.
    pub fn step(&mut self, m: &Measurement, desired: (Point3<f64>, Vector3<f64>)) -> Command {
        let robot = &self.robot;
        let q = &m.joint_positions;
        let frames = robot.forward(q);
        let tip = robot.tip();
        let je = frames.point_jacobian(tip, &frames.link_origin(tip));
        let re = m.tool_position(robot);
        let re_dot = desired.1 + (desired.0 - re) * self.spec.feedback_gain;
        let mut points = Vec::new();
        for pd in &m.pairs {
            if !self.spec.params.is_active(pd.proximity.distance)
                || !self.spec.links.contains(&pd.link)
            {
                continue;
            }
            let Some(normal) = Unit::try_new(pd.proximity.normal, 1e-12) else {
                continue;
            };
            let jacobian = frames.point_jacobian(pd.link, &pd.proximity.point1);
            let cp = CriticalPoint {
                link: pd.link,
                obstacle: pd.obstacle,
                link_point: pd.proximity.point1,
                obstacle_point: pd.proximity.point2,
                normal,
                distance: pd.proximity.distance,
                radius: pd.radius,
                jacobian,
                obstacle_velocity: pd.obstacle_velocity,
            };
            // A point no joint can move (the base) gives no usable row.
            if (normal.transpose() * &cp.jacobian).norm() > 1e-9 {
                points.push(cp);
            }
        }
        let bounds = JointRateBounds::with_positions(&self.limits, q, self.dt);
        let mut input = StepInput {
            je: &je,
            re_dot,
            points: &points,
            bounds: &bounds,
            track: true,
        };
        let main =
            build_qp(self.spec.scheme, &input, &self.spec.params).map(|qp| self.solver.solve(&qp));
        let report = match &main {
            Ok(s) => s.report,
            Err(_) => not_built(),
        };
        let (rates, safe_action, fallback) = match main {
            Ok(s) if s.report.status == Status::Solved => (s.x, SafeAction::None, None),
            _ => {
                input.track = false;
                let fb = build_qp(self.spec.scheme, &input, &self.spec.params)
                    .map(|qp| self.fallback.solve(&qp));
                match fb {
                    Ok(s) if s.report.status == Status::Solved => {
                        (s.x, SafeAction::Avoid, Some(s.report))
                    }
                    Ok(s) => (
                        DVector::zeros(robot.dof()),
                        SafeAction::Hold,
                        Some(s.report),
                    ),
                    Err(_) => (
                        DVector::zeros(robot.dof()),
                        SafeAction::Hold,
                        Some(not_built()),
                    ),
                }
            }
        };
        let rates: Vec<f64> = rates
            .iter()
            .map(|v| if v.is_finite() { *v } else { 0.0 })
            .collect();
        let objective = 0.5 * rates.iter().map(|v| v * v).sum::<f64>();
        Command {
            rates,
            report,
            fallback,
            objective,
            safe_action,
            critical_points: points,
        }
    }
}
