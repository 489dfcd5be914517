//! What a controller sends to the motors each control period, and how it found it.

use crate::scheme::CriticalPoint;
use crate::solver::{SolveReport, Status};
use serde::Serialize;

/// What the arm was told to do when the QP was not solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SafeAction {
    /// The QP was solved; its rates were used.
    None,
    /// The task could not be met exactly: the best-effort tracking QP (least tracking
    /// error under the obstacle rows and bounds) was solved.
    Track,
    /// Tracking dropped: the avoidance-only QP (obstacle rows and bounds) was solved.
    Avoid,
    /// No rate the motors can reach this step keeps every obstacle row: the relaxed QP
    /// (`scheme::build_relaxed_qp`) was solved — the rate bounds hard, every row kept
    /// that can be, the others missed by as little as the window allows, tracking at
    /// best effort — so the arm turns toward satisfying them at the motors' pace (with
    /// acceleration bounds the window moves each step) instead of holding still.
    Relax,
    /// Nothing was solvable: all joint rates zero (or braking toward zero as fast as the
    /// acceleration bounds allow).
    Hold,
}

impl SafeAction {
    /// All actions, from none to the last resort.
    pub const ALL: [SafeAction; 5] = [
        SafeAction::None,
        SafeAction::Track,
        SafeAction::Avoid,
        SafeAction::Relax,
        SafeAction::Hold,
    ];

    /// The name in trace.csv and reports.
    pub fn name(self) -> &'static str {
        match self {
            SafeAction::None => "none",
            SafeAction::Track => "track",
            SafeAction::Avoid => "avoid",
            SafeAction::Relax => "relax",
            SafeAction::Hold => "hold",
        }
    }
}

impl std::fmt::Display for SafeAction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A controller's output for one control period: the joint-rate targets sent to the
/// motors, and how they were found (the QP controller's solve reports, safe action and
/// critical points; a controller without a QP gives only the rates, [`RateCommand::rates`]).
#[derive(Debug, Clone)]
pub struct RateCommand {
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
    /// Answers of this step's solves (main and fallbacks) that the check rejected: a
    /// claimed solution or infeasibility it could not confirm.
    pub rejected: usize,
    /// Critical points that produced rows this step.
    pub critical_points: Vec<CriticalPoint>,
}

impl RateCommand {
    /// A command of a controller without a QP: these rates, status
    /// [`Status::NoQp`], no safe action, no critical points.
    pub fn rates(rates: Vec<f64>) -> Self {
        let objective = 0.5 * rates.iter().map(|v| v * v).sum::<f64>();
        RateCommand {
            rates,
            report: SolveReport::without_solve(Status::NoQp),
            fallback: None,
            objective,
            safe_action: SafeAction::None,
            rejected: 0,
            critical_points: Vec::new(),
        }
    }
}
