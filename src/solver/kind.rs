//! The solver interface and the solvers by name.

use super::{Checked, ClarabelSolver, Dnn, NetworkSettings, Reducing, Sdnn, Solution};
use crate::qp::Qp;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A QP solver. Network solvers keep their state between calls (warm start).
pub trait Solver: Send {
    /// The name used on the command line and in world files.
    fn name(&self) -> &'static str;
    /// Solves `qp`; never panics on a valid `Qp`, never returns NaN.
    fn solve(&mut self, qp: &Qp) -> Solution;
    /// Forgets any state carried from earlier calls.
    fn reset(&mut self);
}

/// The solvers by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// The simplified dual neural network (the paper's).
    Sdnn,
    /// The dual neural network of Zhang & Wang 2004.
    Dnn,
    /// Clarabel's interior-point method.
    Clarabel,
}

impl SolverKind {
    /// All kinds, in CLI order.
    pub const ALL: [SolverKind; 3] = [SolverKind::Sdnn, SolverKind::Dnn, SolverKind::Clarabel];

    /// A fresh solver of this kind, its every answer checked on the QP as posed
    /// ([`Checked`]); `settings` apply to the network solvers.
    pub fn build(self, settings: NetworkSettings) -> Box<dyn Solver> {
        Box::new(Checked::new(self.build_unchecked(settings)))
    }

    /// The solver alone, its claims unchecked: for tests and benchmarks of the solver
    /// itself. Dependent equality rows are reduced before it sees them ([`Reducing`]).
    pub fn build_unchecked(self, settings: NetworkSettings) -> Box<dyn Solver> {
        let core: Box<dyn Solver> = match self {
            SolverKind::Sdnn => Box::new(Sdnn::new(settings)),
            SolverKind::Dnn => Box::new(Dnn::new(settings)),
            SolverKind::Clarabel => Box::new(ClarabelSolver::new()),
        };
        Box::new(Reducing::new(core))
    }

    /// The CLI / world-file name.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Sdnn => "sdnn",
            SolverKind::Dnn => "dnn",
            SolverKind::Clarabel => "clarabel",
        }
    }
}

impl FromStr for SolverKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SolverKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown solver '{s}'; expected one of: sdnn, dnn, clarabel"))
    }
}

impl fmt::Display for SolverKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
