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

/// One step's rows: the task rows, eq. (2)'s escape rows, the other obstacle rows.
type Stacked = (Vec<EqualityRow>, Vec<EqualityRow>, Vec<InequalityRow>);

/// The rows of one step: the task rows (with [`Tracking::Exact`]) and eq. (2)'s escape
/// rows as equalities, every other obstacle row as an inequality.
fn stack(scheme: Scheme, input: &StepInput, params: &SchemeParams) -> Result<Stacked, QpError> {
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
    let task: Vec<EqualityRow> = task_rows
        .map(|k| EqualityRow {
            coefficients: input.je.row(k).iter().copied().collect(),
            rhs: input.re_dot[k],
        })
        .collect();
    let mut escape: Vec<EqualityRow> = Vec::new();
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
            Scheme::Equality => equality::rows(cp, params, &mut escape),
        }
    }
    Ok((task, escape, ineq_rows))
}

/// Builds the QP of `scheme`: minimize ½‖θ̇‖² s.t. Je θ̇ = ṙe (plus escape rows for
/// eq. 2), ξ⁻ ≤ [L; I] θ̇ ≤ ξ⁺ — or, with [`Tracking::BestEffort`], the tracking error
/// as the cost instead of the task rows. Fails when the stacked equality rows are
/// dependent.
pub fn build_qp(scheme: Scheme, input: &StepInput, params: &SchemeParams) -> Result<Qp, QpError> {
    let n = input.je.ncols();
    let (mut eq_rows, escape, ineq_rows) = stack(scheme, input, params)?;
    eq_rows.extend(escape);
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
    // Validated once, with its cost (not once without and again with it).
    let (cost, linear) = match input.tracking {
        Tracking::BestEffort { damping } => {
            let je = input.je;
            let cost = je.transpose() * je + DMatrix::identity(n, n) * damping;
            let linear = -(je.transpose() * &input.re_dot);
            (Some(cost), Some(linear))
        }
        _ => (None, None),
    };
    Qp::with_parts(cost, linear, a, b, f, lower, upper)
}

/// Weight ρ of the shortfalls in the relaxed QP's cost ½ρ‖s‖² (per (m/s)², against the
/// best-effort tracking cost ½‖Je θ̇ − ṙe‖² + ½λ‖θ̇‖²): the tracking gradient is of
/// order ‖Je‖·‖ṙe‖ ≲ 1, so tracking can buy at most ~1e-4 m/s of extra shortfall on a
/// row. A quadratic, not an exact (linear) penalty: a linear weight large enough to be
/// exact puts the unconstrained minimum at s ≈ −weight/curvature, 10¹⁰ or so, beyond
/// what the networks resolve.
pub const RELAX_WEIGHT: f64 = 1e4;

/// The relaxed QP of the last safe action: the rate bounds hard (what the motors can
/// deliver this step), every obstacle row soft. Variables (θ̇, s), one shortfall sᵢ ≥ 0
/// [m/s] per obstacle row, each row divided by its norm: lower ≤ a θ̇ + s, a θ̇ − s ≤
/// upper (eq. (2)'s escape rows both). Minimize ½ρ‖s‖² ([`RELAX_WEIGHT`]) plus the
/// best-effort tracking cost ½‖Je θ̇ − ṙe‖² + ½λ‖θ̇‖². Feasible whenever the rate bounds
/// are: the rows fall short by as little as the window allows (to within ~1e-4 m/s
/// that tracking may buy), so the arm moves toward satisfying them at the motors' pace
/// instead of holding still. The first n entries of x are θ̇. `None` when there are no
/// obstacle rows (nothing to relax).
pub fn build_relaxed_qp(
    scheme: Scheme,
    input: &StepInput,
    params: &SchemeParams,
    damping: f64,
) -> Result<Option<Qp>, QpError> {
    let n = input.je.ncols();
    let exact_off = StepInput {
        tracking: Tracking::Off,
        ..input.clone()
    };
    let (_, escape, ineq_rows) = stack(scheme, &exact_off, params)?;
    let mut soft: Vec<InequalityRow> = ineq_rows;
    soft.extend(escape.into_iter().map(|e| InequalityRow {
        coefficients: e.coefficients,
        lower: e.rhs,
        upper: e.rhs,
    }));
    let k = soft.len();
    if k == 0 {
        return Ok(None);
    }
    let nv = n + k;
    let mut rows: Vec<(Vec<f64>, f64, f64)> = Vec::new();
    for (i, row) in soft.iter().enumerate() {
        let norm = row.coefficients.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm = if norm > 0.0 { norm } else { 1.0 };
        let a: Vec<f64> = row.coefficients.iter().map(|v| v / norm).collect();
        if row.lower.is_finite() {
            let mut c = a.clone();
            c.resize(nv, 0.0);
            c[n + i] = 1.0;
            rows.push((c, row.lower / norm, f64::INFINITY));
        }
        if row.upper.is_finite() {
            let mut c = a;
            c.resize(nv, 0.0);
            c[n + i] = -1.0;
            rows.push((c, f64::NEG_INFINITY, row.upper / norm));
        }
    }
    for j in 0..n {
        let mut c = vec![0.0; nv];
        c[j] = 1.0;
        rows.push((c, input.bounds.lower[j], input.bounds.upper[j]));
    }
    for i in 0..k {
        let mut c = vec![0.0; nv];
        c[n + i] = 1.0;
        rows.push((c, 0.0, f64::INFINITY));
    }
    let p = rows.len();
    let f = DMatrix::from_fn(p, nv, |i, j| rows[i].0[j]);
    let lower = DVector::from_fn(p, |i, _| rows[i].1);
    let upper = DVector::from_fn(p, |i, _| rows[i].2);
    let je = input.je;
    let mut cost = DMatrix::zeros(nv, nv);
    let track = je.transpose() * je + DMatrix::identity(n, n) * damping;
    cost.view_mut((0, 0), (n, n)).copy_from(&track);
    for i in 0..k {
        cost[(n + i, n + i)] = RELAX_WEIGHT;
    }
    let mut linear = DVector::zeros(nv);
    linear
        .rows_mut(0, n)
        .copy_from(&(-(je.transpose() * &input.re_dot)));
    let qp = Qp::with_parts(
        Some(cost),
        Some(linear),
        DMatrix::zeros(0, nv),
        DVector::zeros(0),
        f,
        lower,
        upper,
    )?;
    Ok(Some(qp))
}
