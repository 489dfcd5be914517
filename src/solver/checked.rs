//! Every answer checked on the QP as posed before anyone uses it: a claimed solution
//! must pass `qp::check_solution`, a claimed infeasibility must come with a certificate
//! `qp::certify` proves in exact arithmetic. A claim that fails becomes
//! [`Status::NotConverged`] (the caller takes its safe action), with the claim kept in
//! [`SolveReport::claimed`](super::SolveReport) and the solver's carried state dropped.

use super::{Solution, Solver, Status};
use crate::qp::{Qp, certify, check_solution};

/// A solver whose every answer is checked. [`super::SolverKind::build`] returns these.
pub struct Checked {
    inner: Box<dyn Solver>,
}

impl std::fmt::Debug for Checked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Checked")
            .field("solver", &self.inner.name())
            .finish()
    }
}

impl Checked {
    /// `inner` with the check on its answers.
    pub fn new(inner: Box<dyn Solver>) -> Self {
        Checked { inner }
    }
}

impl Solver for Checked {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn solve(&mut self, qp: &Qp) -> Solution {
        let mut s = self.inner.solve(qp);
        let claimed = s.report.status;
        s.report.claimed = claimed;
        let confirmed = match claimed {
            Status::Solved => {
                let c = check_solution(qp, &s.x, s.multipliers.as_ref());
                s.report.violation = c.violation;
                s.report.kkt = c.kkt;
                c.passes()
            }
            Status::Infeasible => match s.certificate.as_ref().and_then(|d| certify(qp, d)) {
                Some(proof) => {
                    s.certificate = Some(proof);
                    true
                }
                None => false,
            },
            Status::NotConverged | Status::NotBuilt => true,
            // a solver has a QP: this claim is not one it can make
            Status::NoQp => false,
        };
        if !confirmed {
            if let Ok(path) = std::env::var("CLEARANCE_DUMP_REJECTED") {
                use std::io::Write;
                let rows = |m: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
                    (0..m.nrows())
                        .map(|i| m.row(i).iter().copied().collect())
                        .collect()
                };
                let bound = |v: &nalgebra::DVector<f64>| -> Vec<Option<f64>> {
                    v.iter().map(|x| x.is_finite().then_some(*x)).collect()
                };
                let mut line = serde_json::json!({
                    "A": rows(&qp.a), "b": qp.b.iter().collect::<Vec<_>>(),
                    "F": rows(&qp.f), "lower": bound(&qp.lower), "upper": bound(&qp.upper),
                });
                if let Some(q) = &qp.cost {
                    line["Q"] = serde_json::json!(rows(q));
                }
                if let Some(q) = &qp.linear {
                    line["q"] = serde_json::json!(q.iter().collect::<Vec<_>>());
                }
                line["_claimed"] = serde_json::json!(claimed.to_string());
                line["_viol"] = serde_json::json!(s.report.violation);
                line["_kkt"] = serde_json::json!(s.report.kkt);
                line["_iter"] = serde_json::json!(s.report.iterations);
                if let Ok(mut f) = std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(path)
                {
                    let _ = writeln!(f, "{line}");
                }
            }
            s.report.status = Status::NotConverged;
            // A state that led to a wrong claim must not warm-start the next solve.
            self.inner.reset();
        }
        s
    }
}
