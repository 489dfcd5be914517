//! One control step: measured state → critical points → the scheme's QP → joint
//! rates, with a defined safe action when the QP cannot be solved.

use crate::geometry;
use crate::robot::{JointLimits, Robot};
use crate::scheme::{CriticalPoint, JointRateBounds, StepInput, build_qp};
use crate::sim::Simulation;
use crate::solver::{NetworkSettings, SolveReport, Solver, Status};
use crate::world::ControllerSpec;
use nalgebra::{DVector, Point3, Unit, Vector3};
use serde::Serialize;

/// Largest distance measured between a link and an obstacle [m]; beyond it the
/// clearance is reported as this value.
pub const FAR: f64 = 100.0;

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

/// One link–obstacle signed distance measured on the simulated bodies.
#[derive(Debug, Clone)]
pub struct PairDistance {
    /// Chain link index.
    pub link: usize,
    /// Obstacle index.
    pub obstacle: usize,
    /// The closest points and normal.
    pub proximity: geometry::Proximity,
    /// Radius of the link shape involved.
    pub radius: f64,
}

/// Signed distances between links and obstacles (closest shape per pair), exact for
/// every pair closer than `margin` and for each obstacle's closest link, so per-obstacle
/// clearance is exact. Other pairs are skipped when a bounding-sphere lower bound
/// already rules them out.
pub fn measure(robot: &Robot, sim: &Simulation, margin: f64) -> Vec<PairDistance> {
    let poses: Vec<_> = (0..robot.links.len()).map(|li| sim.link_pose(li)).collect();
    let mut out = Vec::new();
    let mut order: Vec<(f64, usize)> = Vec::with_capacity(robot.links.len());
    for j in 0..sim.obstacle_count() {
        let (op, os) = sim.obstacle(j);
        let (oc, orad) = sim.obstacle_bound(j);
        order.clear();
        for (li, pose) in poses.iter().enumerate() {
            let lb = sim
                .link_shapes(li)
                .iter()
                .map(|s| (pose * s.bound.0 - oc).norm() - s.bound.1 - orad)
                .fold(f64::INFINITY, f64::min);
            if lb.is_finite() {
                order.push((lb, li));
            }
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut closest = FAR;
        for &(lb, li) in &order {
            if lb >= margin && lb >= closest {
                break;
            }
            let mut best: Option<PairDistance> = None;
            for s in sim.link_shapes(li) {
                if let Some(p) = geometry::proximity(&(poses[li] * s.local), &s.shape, &op, os, FAR)
                    && best
                        .as_ref()
                        .is_none_or(|b| p.distance < b.proximity.distance)
                {
                    best = Some(PairDistance {
                        link: li,
                        obstacle: j,
                        proximity: p,
                        radius: s.radius,
                    });
                }
            }
            if let Some(b) = best {
                closest = closest.min(b.proximity.distance);
                out.push(b);
            }
        }
    }
    out
}

/// The result of one control step.
#[derive(Debug, Clone)]
pub struct Command {
    /// Joint-rate targets sent to the motors.
    pub rates: Vec<f64>,
    /// The main QP's report.
    pub report: SolveReport,
    /// Objective ½‖θ̇‖² of the commanded rates.
    pub objective: f64,
    /// The fallback taken, if any.
    pub safe_action: SafeAction,
    /// Critical points that produced rows this step.
    pub critical_points: Vec<CriticalPoint>,
}

/// The controller: scheme, solver (whose state persists), and its settings.
pub struct Controller {
    spec: ControllerSpec,
    solver: Box<dyn Solver>,
    fallback: Box<dyn Solver>,
    limits: Vec<JointLimits>,
    dt: f64,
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
            solver: spec.solver.build(settings),
            fallback: spec.solver.build(settings),
            limits: robot.limits(),
            dt,
        }
    }

    /// Computes joint rates from the measured joint positions, end-effector position,
    /// pair distances, and the desired position/velocity.
    pub fn step(
        &mut self,
        robot: &Robot,
        sim: &Simulation,
        q: &[f64],
        re: &Point3<f64>,
        desired: (Point3<f64>, Vector3<f64>),
        pairs: &[PairDistance],
    ) -> Command {
        let frames = robot.forward(q);
        let tip = robot.tip();
        let je = frames.point_jacobian(tip, &frames.link_origin(tip));
        let re_dot = desired.1 + (desired.0 - re) * self.spec.feedback_gain;
        let margin = self.spec.params.safety_margin;
        let mut points = Vec::new();
        for pd in pairs {
            if pd.proximity.distance >= margin || !self.spec.links.contains(&pd.link) {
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
                obstacle_velocity: sim.obstacle_velocity_at(pd.obstacle, &pd.proximity.point2),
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
            Err(_) => SolveReport {
                status: Status::Infeasible,
                iterations: 0,
                residual: f64::INFINITY,
                objective: 0.0,
            },
        };
        let (rates, safe_action) = match main {
            Ok(s) if s.report.status == Status::Solved => (s.x, SafeAction::None),
            _ => {
                input.track = false;
                match build_qp(self.spec.scheme, &input, &self.spec.params)
                    .map(|qp| self.fallback.solve(&qp))
                {
                    Ok(s) if s.report.status == Status::Solved => (s.x, SafeAction::Avoid),
                    _ => (DVector::zeros(robot.dof()), SafeAction::Hold),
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
            objective,
            safe_action,
            critical_points: points,
        }
    }
}
