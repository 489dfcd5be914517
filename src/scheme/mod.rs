//! Turning one control step's geometry into a [`Qp`]: the task row Je θ̇ = ṙe, the
//! joint-rate bounds, and one group of rows per critical point, stacked per scheme.

mod bounds;
mod critical_point;

pub use bounds::JointRateBounds;
pub use critical_point::CriticalPoint;

use crate::qp::{Qp, QpError};
use nalgebra::{DMatrix, DVector, Matrix3xX, Vector3};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How critical points constrain the joint rates (shared/README §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Eq. (5), the paper's: (C − O)ᵀ(Jc θ̇ − vO) ≥ c, one row per point.
    Inequality,
    /// Eq. (6), Zhang & Wang 2004: sgn(C − O)ₖ (Jc θ̇ − vO)ₖ ≥ 0, three rows per point.
    Sign,
    /// Eq. (2): Jc θ̇ = ṙc, an escape velocity along OC, three equality rows per point.
    Equality,
    /// Tracking only: obstacles are ignored.
    None,
}

impl Scheme {
    /// All schemes, in CLI order.
    pub const ALL: [Scheme; 4] = [
        Scheme::Inequality,
        Scheme::Sign,
        Scheme::Equality,
        Scheme::None,
    ];

    /// The world-file / CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Inequality => "inequality",
            Scheme::Sign => "sign",
            Scheme::Equality => "equality",
            Scheme::None => "none",
        }
    }
}

impl FromStr for Scheme {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Scheme::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!("unknown scheme '{s}'; expected one of: inequality, sign, equality, none")
            })
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Constants of the obstacle rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchemeParams {
    /// c of eq. (5) [m²/s]: |OC| d|OC|/dt ≥ c while a point is active.
    pub c: f64,
    /// Escape speed of eq. (2) at zero clearance [m/s]; it falls linearly to 0 at the margin.
    pub escape_speed: f64,
    /// Safety margin [m]: surface clearance below which a point is active.
    pub safety_margin: f64,
    /// Feed each obstacle's velocity vO into its rows.
    pub obstacle_velocity: bool,
}

impl Default for SchemeParams {
    fn default() -> Self {
        SchemeParams {
            c: 5e-4,
            escape_speed: 0.05,
            safety_margin: 0.04,
            obstacle_velocity: true,
        }
    }
}

/// Everything one step's QP is built from.
#[derive(Debug, Clone)]
pub struct StepInput<'a> {
    /// End-effector position Jacobian Je (3×n).
    pub je: &'a Matrix3xX<f64>,
    /// Commanded end-effector velocity ṙe [m/s].
    pub re_dot: Vector3<f64>,
    /// Critical points found this step (any clearance; inactive ones are skipped).
    pub points: &'a [CriticalPoint],
    /// Joint-rate bounds l ≤ θ̇ ≤ u.
    pub bounds: &'a JointRateBounds,
    /// Include the task rows Je θ̇ = ṙe (false: avoidance only, the safe fallback).
    pub track: bool,
}

/// Builds the QP of `scheme`: minimize ½‖θ̇‖² s.t. Je θ̇ = ṙe (plus escape rows for
/// eq. 2), ξ⁻ ≤ [L; I] θ̇ ≤ ξ⁺. Fails when the stacked equality rows are dependent.
pub fn build_qp(scheme: Scheme, input: &StepInput, params: &SchemeParams) -> Result<Qp, QpError> {
    let n = input.je.ncols();
    let task_rows = if input.track { 0..3 } else { 0..0 };
    let mut eq_rows: Vec<(Vec<f64>, f64)> = task_rows
        .map(|k| (input.je.row(k).iter().copied().collect(), input.re_dot[k]))
        .collect();
    let mut ineq_rows: Vec<(Vec<f64>, f64, f64)> = Vec::new();
    let active = input
        .points
        .iter()
        .filter(|p| p.distance < params.safety_margin);
    for cp in active {
        let v_o = if params.obstacle_velocity {
            cp.obstacle_velocity
        } else {
            Vector3::zeros()
        };
        match scheme {
            Scheme::None => {}
            Scheme::Inequality => {
                // (C − O)ᵀ(Jc θ̇ − vO) ≥ c with C − O = ρ n, ρ = |OC| (eq. 5).
                let oc = cp.offset();
                let row = oc.transpose() * &cp.jacobian;
                ineq_rows.push((
                    row.iter().copied().collect(),
                    params.c + oc.dot(&v_o),
                    f64::INFINITY,
                ));
            }
            Scheme::Sign => {
                let oc = cp.offset();
                for k in 0..3 {
                    let sg = if oc[k] > 0.0 {
                        1.0
                    } else if oc[k] < 0.0 {
                        -1.0
                    } else {
                        continue;
                    };
                    let row: Vec<f64> = cp.jacobian.row(k).iter().map(|v| sg * v).collect();
                    ineq_rows.push((row, sg * v_o[k], f64::INFINITY));
                }
            }
            Scheme::Equality => {
                let ramp = (1.0 - cp.distance.max(0.0) / params.safety_margin).clamp(0.0, 1.0);
                let rc = cp.normal.into_inner() * (params.escape_speed * ramp) + v_o;
                for k in 0..3 {
                    eq_rows.push((cp.jacobian.row(k).iter().copied().collect(), rc[k]));
                }
            }
        }
    }
    let m = eq_rows.len();
    let a = DMatrix::from_fn(m, n, |i, j| eq_rows[i].0[j]);
    let b = DVector::from_fn(m, |i, _| eq_rows[i].1);
    let p = ineq_rows.len() + n;
    let mut f = DMatrix::zeros(p, n);
    let mut lower = DVector::zeros(p);
    let mut upper = DVector::zeros(p);
    for (i, (row, lo, hi)) in ineq_rows.iter().enumerate() {
        for j in 0..n {
            f[(i, j)] = row[j];
        }
        lower[i] = *lo;
        upper[i] = *hi;
    }
    let o = ineq_rows.len();
    for j in 0..n {
        f[(o + j, j)] = 1.0;
        lower[o + j] = input.bounds.lower[j];
        upper[o + j] = input.bounds.upper[j];
    }
    Qp::new(a, b, f, lower, upper)
}
