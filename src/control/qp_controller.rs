//! The built-in controller, the paper's: from one sensed snapshot and the desired tool
//! motion, the scheme's QP (eq. 5 by default), solved and checked, to the joint rates
//! sent to the motors, with a defined safe action when the QP cannot be solved.

use super::{Controller, ControllerSpec, Proximity, RateCommand, SafeAction, Sensed};
use crate::robot::{JointLimits, Robot};
use crate::scheme::{
    CriticalPoint, JointRateBounds, Partner, Scheme, StepInput, Tracking, build_qp,
    build_relaxed_qp,
};
use crate::solver::{NetworkSettings, SolveReport, Solver, Status};
use crate::trajectory::{Goal, rotation_error};
use nalgebra::{DMatrix, DVector, Matrix3xX, Unit, Vector3};

/// The critical point of a measured pair (link, its shape, the partner, the partner's
/// shape), or `None` when its normal is undefined or no joint can move C along it (the
/// base): such a point gives no usable row.
fn critical_point(
    (link, shape, partner, partner_shape): (usize, usize, Partner, usize),
    p: &Proximity,
    radius: f64,
    jacobian: Matrix3xX<f64>,
    obstacle_velocity: Vector3<f64>,
) -> Option<CriticalPoint> {
    let normal = Unit::try_new(p.normal, 1e-12)?;
    ((normal.transpose() * &jacobian).norm() > 1e-9).then_some(CriticalPoint {
        link,
        shape,
        partner,
        partner_shape,
        link_point: p.point1,
        obstacle_point: p.point2,
        normal,
        distance: p.distance,
        radius,
        jacobian,
        obstacle_velocity,
    })
}

/// The report of a QP that could not be built: no solver ran.
fn not_built() -> SolveReport {
    SolveReport::without_solve(Status::NotBuilt)
}

/// The QP controller: scheme, solver (whose state persists), and its settings.
pub struct QpController {
    spec: ControllerSpec,
    robot: Robot,
    solver: Box<dyn Solver>,
    fallback: Box<dyn Solver>,
    limits: Vec<JointLimits>,
    dt: f64,
    /// The last command (the motors' present target), for acceleration bounds.
    prev: Option<Vec<f64>>,
}

impl std::fmt::Debug for QpController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpController")
            .field("spec", &self.spec)
            .field("solver", &self.solver.name())
            .field("dt", &self.dt)
            .finish_non_exhaustive()
    }
}

impl QpController {
    /// The hold command: all rates zero, or as near zero as the acceleration bounds let
    /// the motors brake from the previous command in one step.
    fn hold(&self) -> DVector<f64> {
        let n = self.robot.dof();
        match (&self.spec.max_joint_acceleration, &self.prev) {
            (Some(a), Some(prev)) => DVector::from_fn(n, |k, _| {
                let dv = a[k] * self.dt;
                0.0_f64.clamp(prev[k] - dv, prev[k] + dv)
            }),
            _ => DVector::zeros(n),
        }
    }

    /// A controller for `robot` (its joint limits bound the rates) and time step `dt`.
    /// The networks get dt/ε Euler steps (τ = 1 each) per control period: the network
    /// time the analog circuit would have had.
    pub fn new(spec: &ControllerSpec, robot: &Robot, dt: f64) -> Self {
        let settings = NetworkSettings {
            max_iterations: ((dt / spec.epsilon).ceil() as usize).clamp(50, 100_000),
            polish: spec.polish,
            accelerate: spec.momentum,
            ..NetworkSettings::default()
        };
        let mut spec = spec.clone();
        // The rows are held for dt: their discrete-time form (SchemeParams::period).
        spec.params.period = Some(dt);
        QpController {
            solver: spec.solver.build(settings),
            fallback: spec.solver.build(settings),
            spec,
            robot: robot.clone(),
            limits: robot.limits(),
            dt,
            prev: None,
        }
    }
}

impl Controller for QpController {
    fn name(&self) -> &str {
        "qp"
    }

    /// Joint rates from one sensed snapshot and the goal: ṙe = ṙd + K(rd − re), the feedback
    /// capped at `max_task_speed`, and with an orientation goal ω = ω_d + K·log(R_d R_eᵀ)
    /// (m = 6, the feedback capped at `max_task_angular_speed`); the critical points are the measured pairs within the scheme's activation
    /// distance on the checked links. Safe actions, in order: best-effort tracking,
    /// avoidance only, the relaxed QP, hold.
    fn command(&mut self, m: &Sensed, goal: &Goal) -> RateCommand {
        let robot = &self.robot;
        let q = &m.joint_positions;
        let frames = robot.forward(q);
        let tip = robot.tip();
        let jp = frames.point_jacobian(tip, &frames.link_origin(tip));
        let re = m.tool_position(robot);
        let k = self.spec.feedback_gain;
        let mut feedback = (goal.position - re) * k;
        let speed = feedback.norm();
        if speed > self.spec.max_task_speed {
            feedback *= self.spec.max_task_speed / speed;
        }
        let linear = goal.velocity + feedback;
        let n = robot.dof();
        let (je, re_dot) = match &goal.orientation {
            None => (
                DMatrix::from_fn(3, n, |i, j| jp[(i, j)]),
                DVector::from_column_slice(linear.as_slice()),
            ),
            Some((rd, wd)) => {
                let jw = frames.angular_jacobian(tip);
                let mut turn = rotation_error(rd, &m.link_poses[tip].rotation) * k;
                let rate = turn.norm();
                if rate > self.spec.max_task_angular_speed {
                    turn *= self.spec.max_task_angular_speed / rate;
                }
                let w = wd + turn;
                (
                    DMatrix::from_fn(6, n, |i, j| if i < 3 { jp[(i, j)] } else { jw[(i - 3, j)] }),
                    DVector::from_fn(6, |i, _| if i < 3 { linear[i] } else { w[i - 3] }),
                )
            }
        };
        let scheme = self.spec.scheme;
        let mut points = Vec::new();
        // Without a scheme no point produces rows.
        let pairs = if scheme == Scheme::None {
            &[][..]
        } else {
            &m.pairs[..]
        };
        for pd in pairs {
            if !self.spec.params.is_active(scheme, pd.proximity.distance)
                || !self.spec.links.contains(&pd.link)
            {
                continue;
            }
            let jacobian = frames.point_jacobian(pd.link, &pd.proximity.point1);
            points.extend(critical_point(
                (pd.link, pd.shape, Partner::Obstacle(pd.obstacle), 0),
                &pd.proximity,
                pd.radius,
                jacobian,
                pd.obstacle_velocity,
            ));
        }
        // Self-collision: link a kept from link b by the relative motion of C (on a)
        // and O (on b), J_a(C) − J_b(O); at least one of them a checked link.
        let self_pairs = if self.spec.self_collision && scheme != Scheme::None {
            &m.self_pairs[..]
        } else {
            &[][..]
        };
        for sd in self_pairs {
            let checked = |l: usize| self.spec.links.contains(&l);
            if !self.spec.params.is_active(scheme, sd.proximity.distance)
                || !(checked(sd.link) || checked(sd.other))
            {
                continue;
            }
            let jacobian = frames.point_jacobian(sd.link, &sd.proximity.point1)
                - frames.point_jacobian(sd.other, &sd.proximity.point2);
            points.extend(critical_point(
                (sd.link, sd.shape, Partner::Link(sd.other), sd.other_shape),
                &sd.proximity,
                sd.radius,
                jacobian,
                Vector3::zeros(),
            ));
        }
        let bounds = match &self.spec.max_joint_acceleration {
            None => JointRateBounds::with_positions(&self.limits, q, self.dt),
            Some(a) => {
                let prev = self.prev.as_deref().unwrap_or(&m.joint_rates);
                JointRateBounds::deliverable(&self.limits, q, self.dt, prev, a)
            }
        };
        let mut input = StepInput {
            je: &je,
            re_dot,
            points: &points,
            bounds: &bounds,
            tracking: Tracking::Exact,
        };
        let params = &self.spec.params;
        let main = build_qp(scheme, &input, params).map(|qp| self.solver.solve(&qp));
        let report = match &main {
            Ok(s) => s.report,
            Err(_) => not_built(),
        };
        let mut rejected = usize::from(report.rejected());
        let (rates, safe_action, fallback) = match main {
            Ok(s) if s.report.status == Status::Solved => (s.x, SafeAction::None, None),
            _ => {
                let mut last = not_built();
                let mut chosen = None;
                let fallbacks = [
                    (
                        Tracking::BestEffort {
                            damping: self.spec.best_effort_damping,
                        },
                        SafeAction::Track,
                    ),
                    (Tracking::Off, SafeAction::Avoid),
                ];
                for (tracking, action) in fallbacks {
                    input.tracking = tracking;
                    match build_qp(scheme, &input, params).map(|qp| self.fallback.solve(&qp)) {
                        Ok(s) if s.report.status == Status::Solved => {
                            chosen = Some((s.x, action, Some(s.report)));
                            break;
                        }
                        Ok(s) => {
                            rejected += usize::from(s.report.rejected());
                            last = s.report;
                        }
                        Err(_) => last = not_built(),
                    }
                }
                if chosen.is_none() {
                    let damping = self.spec.best_effort_damping;
                    match build_relaxed_qp(scheme, &input, params, damping) {
                        Ok(Some(qp)) => {
                            let s = self.fallback.solve(&qp);
                            rejected += usize::from(s.report.rejected());
                            if s.report.status == Status::Solved {
                                let rates = s.x.rows(0, n).into_owned();
                                chosen = Some((rates, SafeAction::Relax, Some(s.report)));
                            } else {
                                last = s.report;
                            }
                        }
                        Ok(None) => {}
                        Err(_) => last = not_built(),
                    }
                }
                chosen.unwrap_or((self.hold(), SafeAction::Hold, Some(last)))
            }
        };
        // The check accepts an answer up to its tolerance outside a row; the rate
        // bounds are what the motors can deliver, so the command is put inside them.
        let rates: Vec<f64> = rates
            .iter()
            .enumerate()
            .map(|(j, v)| {
                let v = if v.is_finite() { *v } else { 0.0 };
                let (lo, hi) = (bounds.lower[j], bounds.upper[j]);
                if lo <= hi { v.clamp(lo, hi) } else { v }
            })
            .collect();
        self.prev = Some(rates.clone());
        let objective = 0.5 * rates.iter().map(|v| v * v).sum::<f64>();
        RateCommand {
            rates,
            report,
            fallback,
            objective,
            safe_action,
            rejected,
            critical_points: points,
        }
    }
}
