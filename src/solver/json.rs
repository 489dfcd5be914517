//! The JSON Lines form of a [`Qp`] and of a solver's answer (`clearance qp`).

use super::{Solution, Solver, Status};
use crate::qp::{MAX_QP_ENTRY, MAX_ROWS, MAX_VARIABLES, Qp, row_violation};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Longest problem line accepted, in bytes without its newline (16 MiB). It bounds what
/// one line can make the reader allocate; the solvers' own sizes are bounded by
/// [`MAX_VARIABLES`] and [`MAX_ROWS`].
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/qp_cmd.rs) and tests/qp_bad_input.rs use it.
#[doc(hidden)]
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// One problem line: `A` and `F` as lists of rows; `null` in `lower`/`upper` is unbounded.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a QP object: {\"A\": [[...]], \"b\": [...], \"F\": [[...]], \"lower\": [...], \"upper\": [...]} (\"Q\" and \"q\" optional)"
)]
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/qp_cmd.rs) and tests/checked_answers.rs use it.
#[doc(hidden)]
pub struct QpJson {
    /// Equality rows.
    #[serde(rename = "A", default)]
    pub a: Vec<Vec<f64>>,
    /// Equality right-hand side.
    #[serde(default)]
    pub b: Vec<f64>,
    /// Inequality rows.
    #[serde(rename = "F", default)]
    pub f: Vec<Vec<f64>>,
    /// Lower bounds (null: −∞).
    #[serde(default)]
    pub lower: Vec<Option<f64>>,
    /// Upper bounds (null: +∞).
    #[serde(default)]
    pub upper: Vec<Option<f64>>,
    /// Optional cost matrix rows.
    #[serde(rename = "Q", default)]
    pub cost: Option<Vec<Vec<f64>>>,
    /// Optional linear cost.
    #[serde(default)]
    pub q: Option<Vec<f64>>,
}

/// One result line.
#[derive(Debug, Serialize, Deserialize)]
// Hidden from the docs (not library API): outside its module only the binary
// (src/cli/qp_cmd.rs) and tests/qp_bad_input.rs use it.
#[doc(hidden)]
pub struct ResultJson {
    /// "solved", "infeasible" or "not_converged", after the check.
    pub status: Status,
    /// What the solver said before the check ("solved", "infeasible" or
    /// "not_converged"); differs from `status` when the check rejected the claim.
    pub claimed: Status,
    /// The solution (the last iterate unless solved).
    pub x: Vec<f64>,
    /// ½xᵀQx + qᵀx.
    pub objective: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// The check's largest distance from x to a row's set, in x's units
    /// (`qp::row_violation`; ≤ `qp::TOLERANCE` when solved).
    pub residual: f64,
    /// The check's relative KKT residual with the solver's multipliers, for a claimed
    /// solution whose solver returned them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kkt: Option<f64>,
}

fn matrix(rows: &[Vec<f64>], n: usize, what: &str) -> Result<DMatrix<f64>, String> {
    for (i, r) in rows.iter().enumerate() {
        if r.len() != n {
            return Err(format!(
                "{what} row {i} has {} entries, expected {n}",
                r.len()
            ));
        }
    }
    Ok(DMatrix::from_fn(rows.len(), n, |i, j| rows[i][j]))
}

/// One number of the line: finite and of magnitude at most [`MAX_QP_ENTRY`]; `at`
/// names it (`F[0][1]`) and is only formatted for the message.
fn number(value: f64, at: impl FnOnce() -> String) -> Result<(), String> {
    if !value.is_finite() {
        Err(format!("{} is {value}; expected a finite number", at()))
    } else if value.abs() > MAX_QP_ENTRY {
        Err(format!(
            "{} is {value:e}; expected a number of magnitude at most {MAX_QP_ENTRY:e}",
            at()
        ))
    } else {
        Ok(())
    }
}

fn rows_in_range(what: &str, rows: &[Vec<f64>]) -> Result<(), String> {
    for (i, r) in rows.iter().enumerate() {
        for (j, &v) in r.iter().enumerate() {
            number(v, || format!("{what}[{i}][{j}]"))?;
        }
    }
    Ok(())
}

/// A serde message in the words of the line format (lists, objects, numbers), not
/// Rust's (sequence, map, f64, struct).
fn in_json_words(message: &str) -> String {
    [
        ("expected a sequence", "expected a list"),
        ("invalid type: sequence", "invalid type: a list"),
        ("expected a map", "expected an object"),
        ("invalid type: map", "invalid type: an object"),
        ("expected f64", "expected a number"),
        ("unknown field", "unknown key"),
        ("missing field", "missing key"),
    ]
    .iter()
    .fold(message.to_string(), |m, (from, to)| m.replace(from, to))
}

impl QpJson {
    /// Parses one line. A syntax or type error names where it is, e.g.
    /// `b[0]: number out of range at line 1 column 23` for `1e999`.
    pub fn parse(line: &str) -> Result<QpJson, String> {
        let mut de = serde_json::Deserializer::from_str(line);
        let parsed: QpJson = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let known = e
                .path()
                .iter()
                .any(|s| !matches!(s, serde_path_to_error::Segment::Unknown));
            let message = if known {
                format!("{}: {}", e.path(), e.inner())
            } else {
                e.into_inner().to_string()
            };
            in_json_words(&message)
        })?;
        de.end().map_err(|e| e.to_string())?;
        Ok(parsed)
    }

    /// The number of variables, after checking every size against the limits and every
    /// number for range, all before any matrix is allocated.
    fn checked_n(&self) -> Result<usize, String> {
        let cost = self.cost.as_deref().unwrap_or_default();
        let (n, from) = if let Some(r) = self.a.first() {
            (r.len(), "A[0]")
        } else if let Some(r) = self.f.first() {
            (r.len(), "F[0]")
        } else if let Some(r) = cost.first() {
            (r.len(), "Q[0]")
        } else if let Some(q) = &self.q {
            (q.len(), "q")
        } else {
            return Err("cannot tell the number of variables: A, F, Q and q are all empty".into());
        };
        if n == 0 {
            return Err(format!("{from} is empty: a QP needs at least one variable"));
        }
        if n > MAX_VARIABLES {
            return Err(format!(
                "{from} has {n} entries: at most {MAX_VARIABLES} variables are supported"
            ));
        }
        for (what, rows) in [("A", &self.a), ("F", &self.f)] {
            if rows.len() > MAX_ROWS {
                return Err(format!(
                    "{what} has {} rows: at most {MAX_ROWS} are supported",
                    rows.len()
                ));
            }
        }
        rows_in_range("A", &self.a)?;
        rows_in_range("F", &self.f)?;
        rows_in_range("Q", cost)?;
        for (i, &v) in self.b.iter().enumerate() {
            number(v, || format!("b[{i}]"))?;
        }
        for (i, &v) in self.q.as_deref().unwrap_or_default().iter().enumerate() {
            number(v, || format!("q[{i}]"))?;
        }
        for (what, bounds) in [("lower", &self.lower), ("upper", &self.upper)] {
            for (i, v) in bounds.iter().enumerate() {
                if let Some(v) = *v {
                    number(v, || format!("{what}[{i}]"))?;
                }
            }
        }
        Ok(n)
    }

    /// Checks sizes (against [`MAX_VARIABLES`] and [`MAX_ROWS`] first) and numbers, then
    /// builds the validated [`Qp`].
    pub fn to_qp(&self) -> Result<Qp, String> {
        let n = self.checked_n()?;
        let a = matrix(&self.a, n, "A")?;
        let f = matrix(&self.f, n, "F")?;
        let lower = DVector::from_iterator(
            self.lower.len(),
            self.lower.iter().map(|v| v.unwrap_or(f64::NEG_INFINITY)),
        );
        let upper = DVector::from_iterator(
            self.upper.len(),
            self.upper.iter().map(|v| v.unwrap_or(f64::INFINITY)),
        );
        let cost = match &self.cost {
            Some(c) => Some(matrix(c, n, "Q")?),
            None => None,
        };
        let linear = self.q.as_ref().map(|q| DVector::from_column_slice(q));
        Qp::new(a, DVector::from_column_slice(&self.b), f, lower, upper)
            .and_then(|qp| qp.with_cost(cost, linear))
            .map_err(|e| e.to_string())
    }
}

impl ResultJson {
    /// The result line of `sol`, a solve of `qp`, holding only finite numbers (JSON has
    /// no NaN or ∞; serde would write `null`). If the solver's x, objective or residual
    /// is not finite, the line reports x = 0 with its objective and residual, and
    /// `not_converged` in place of `solved` (an `infeasible` verdict rests on a
    /// certificate, not on x, and is kept).
    pub fn new(qp: &Qp, sol: &Solution) -> Self {
        let finite = sol.x.iter().all(|v| v.is_finite())
            && sol.report.objective.is_finite()
            && sol.report.violation.is_finite();
        let kkt = sol.report.kkt.filter(|k| k.is_finite());
        if finite {
            return ResultJson {
                status: sol.report.status,
                claimed: sol.report.claimed,
                x: sol.x.iter().copied().collect(),
                objective: sol.report.objective,
                iterations: sol.report.iterations,
                residual: sol.report.violation,
                kkt,
            };
        }
        let x = DVector::zeros(qp.n());
        let status = match sol.report.status {
            Status::Solved => Status::NotConverged,
            other => other,
        };
        let or_max = |v: f64| if v.is_finite() { v } else { f64::MAX };
        ResultJson {
            status,
            claimed: sol.report.claimed,
            objective: or_max(qp.objective(&x)),
            residual: or_max(row_violation(qp, &x)),
            x: x.iter().copied().collect(),
            iterations: sol.report.iterations,
            kkt,
        }
    }

    /// Solves `qp` with `solver` and returns the result line ([`ResultJson::new`]). A
    /// panic inside the solver is caught and returned as the error (naming the solver
    /// and the panic's message), and the solver is reset so that no state from the
    /// broken solve carries into the next call.
    pub fn solve(solver: &mut dyn Solver, qp: &Qp) -> Result<Self, String> {
        match catch_unwind(AssertUnwindSafe(|| solver.solve(qp))) {
            Ok(sol) => Ok(ResultJson::new(qp, &sol)),
            Err(payload) => {
                solver.reset();
                let message = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "(no message)".into());
                Err(format!("solver {} panicked: {message}", solver.name()))
            }
        }
    }
}
