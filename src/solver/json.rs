//! The JSON Lines form of a [`Qp`] and of a solver's answer (`clearance qp`).

use super::{Solution, Status};
use crate::qp::Qp;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// One problem line: `A` and `F` as lists of rows; `null` in `lower`/`upper` is unbounded.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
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
pub struct ResultJson {
    /// "solved", "infeasible" or "not_converged".
    pub status: Status,
    /// The solution (the last iterate unless solved).
    pub x: Vec<f64>,
    /// ½xᵀQx + qᵀx.
    pub objective: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// KKT residual.
    pub residual: f64,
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

impl QpJson {
    /// Checks sizes and builds the validated [`Qp`].
    pub fn to_qp(&self) -> Result<Qp, String> {
        let n = self
            .a
            .first()
            .or(self.f.first())
            .or(self.cost.as_ref().and_then(|c| c.first()))
            .map(|r| r.len())
            .or(self.q.as_ref().map(|q| q.len()))
            .ok_or("cannot tell the number of variables: A, F, Q and q are all empty")?;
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

impl From<&Solution> for ResultJson {
    fn from(s: &Solution) -> Self {
        ResultJson {
            status: s.report.status,
            x: s.x.iter().copied().collect(),
            objective: s.report.objective,
            iterations: s.report.iterations,
            residual: s.report.residual,
        }
    }
}
