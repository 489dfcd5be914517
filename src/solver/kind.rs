//! The solver interface and the solvers by name.

use super::{Checked, ClarabelSolver, Dnn, NetworkSettings, Reducing, Sdnn, Solution};
use crate::qp::Qp;
use serde::{Deserialize, Serialize};

/// A QP solver. Network solvers keep their state between calls (warm start).
pub trait Solver: Send {
    /// The name used on the command line and in world files.
    fn name(&self) -> &'static str;
    /// Solves `qp`; never panics on a valid `Qp`, never returns NaN.
    fn solve(&mut self, qp: &Qp) -> Solution;
    /// Forgets any state carried from earlier calls.
    fn reset(&mut self);
}

named_enum! {
    /// The solvers by name.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    pub enum SolverKind("solver") {
        /// The simplified dual neural network (the paper's; the world-file default).
        #[default]
        Sdnn = "sdnn",
        /// The dual neural network of Zhang & Wang 2004.
        Dnn = "dnn",
        /// Clarabel's interior-point method.
        Clarabel = "clarabel",
    }
}

impl SolverKind {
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
}
