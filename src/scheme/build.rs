//! Stacking one step's rows into a [`Qp`]: the task rows, each active critical point's
//! rows in the scheme's form, and the joint-rate bounds.

use super::{
    CriticalPoint, JointRateBounds, Scheme, SchemeParams, damper, equality, inequality, sign,
};
use crate::qp::{Qp, QpError};
use nalgebra::{DMatrix, DVector};

/// What the QP asks of the tool.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tracking {
    /// Je θ̇ = ṙe exactly, at least ½‖θ̇‖² (the paper's QP).
    Exact,
    /// The best the constraints allow: minimize ½‖Je θ̇ − ṙe‖² + ½λ‖θ̇‖² (the first safe
    /// action; feasible whenever the avoidance-only QP is).
    BestEffort {
        /// λ [m²/rad²]: how much joint-rate size is worth against tracking error.
        damping: f64,
    },
    /// No task: avoidance only, at least ½‖θ̇‖².
    Off,
}

/// Everything one step's QP is built from.
#[derive(Debug, Clone)]
pub struct StepInput<'a> {
    /// Task Jacobian Je (m×n): the tool's 3 position rows, then its 3 angular rows Jω
    /// when the task sets the orientation (m = 6).
    pub je: &'a DMatrix<f64>,
    /// Commanded task velocity ṙe (m): [m/s], then [rad/s] for the angular rows.
    pub re_dot: DVector<f64>,
    /// Critical points found this step (any clearance; inactive ones are skipped).
    pub points: &'a [CriticalPoint],
    /// Joint-rate bounds l ≤ θ̇ ≤ u.
    pub bounds: &'a JointRateBounds,
    /// What the QP asks of the tool.
    pub tracking: Tracking,
}

/// One equality row a θ̇ = rhs.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct EqualityRow {
    pub(super) coefficients: Vec<f64>,
    pub(super) rhs: f64,
}

/// One inequality row lower ≤ a θ̇ ≤ upper.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct InequalityRow {
    pub(super) coefficients: Vec<f64>,
    pub(super) lower: f64,
    pub(super) upper: f64,
}

/// Builds the QP of `scheme`: minimize ½‖θ̇‖² s.t. Je θ̇ = ṙe (plus escape rows for
/// eq. 2), ξ⁻ ≤ [L; I] θ̇ ≤ ξ⁺ — or, with [`Tracking::BestEffort`], the tracking error
/// as the cost instead of the task rows. Fails when the stacked equality rows are
/// dependent.
pub fn build_qp(scheme: Scheme, input: &StepInput, params: &SchemeParams) -> Result<Qp, QpError> {
    let n = input.je.ncols();
    if input.re_dot.len() != input.je.nrows() {
        return Err(QpError::Shape {
            what: "task velocity ṙe",
            expected: format!("{} rows (one per row of Je)", input.je.nrows()),
            got: format!("{}", input.re_dot.len()),
        });
    }
    let task_rows = if input.tracking == Tracking::Exact {
        0..input.je.nrows()
    } else {
        0..0
    };
    let mut eq_rows: Vec<EqualityRow> = task_rows
        .map(|k| EqualityRow {
            coefficients: input.je.row(k).iter().copied().collect(),
            rhs: input.re_dot[k],
        })
        .collect();
    let mut ineq_rows: Vec<InequalityRow> = Vec::new();
    for cp in input
        .points
        .iter()
        .filter(|p| params.is_active(scheme, p.distance))
    {
        match scheme {
            Scheme::None => {}
            Scheme::Inequality => inequality::rows(cp, params, &mut ineq_rows),
            Scheme::Damper => damper::rows(cp, params, &mut ineq_rows),
            Scheme::Sign => sign::rows(cp, params, &mut ineq_rows),
            Scheme::Equality => equality::rows(cp, params, &mut eq_rows),
        }
    }
    let m = eq_rows.len();
    let a = DMatrix::from_fn(m, n, |i, j| eq_rows[i].coefficients[j]);
    let b = DVector::from_fn(m, |i, _| eq_rows[i].rhs);
    let o = ineq_rows.len();
    let p = o + n;
    let mut f = DMatrix::zeros(p, n);
    let mut lower = DVector::zeros(p);
    let mut upper = DVector::zeros(p);
    for (i, row) in ineq_rows.iter().enumerate() {
        for j in 0..n {
            f[(i, j)] = row.coefficients[j];
        }
        lower[i] = row.lower;
        upper[i] = row.upper;
    }
    for j in 0..n {
        f[(o + j, j)] = 1.0;
        lower[o + j] = input.bounds.lower[j];
        upper[o + j] = input.bounds.upper[j];
    }
    let qp = Qp::new(a, b, f, lower, upper)?;
    Ok(match input.tracking {
        Tracking::BestEffort { damping } => {
            let je = input.je;
            let cost = je.transpose() * je + DMatrix::identity(n, n) * damping;
            let linear = -(je.transpose() * &input.re_dot);
            qp.with_cost(Some(cost), Some(linear))?
        }
        _ => qp,
    })
}
