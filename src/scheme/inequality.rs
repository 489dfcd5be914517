//! Eq. (5), the paper's row: (C − O)ᵀ(Jc θ̇ − vO) ≥ c, one row per critical point.

use super::{CriticalPoint, InequalityRow, SchemeParams};

/// The row of eq. (5) with C − O = ρ n, ρ = |OC| measured from the link's axis.
pub(super) fn rows(cp: &CriticalPoint, params: &SchemeParams, out: &mut Vec<InequalityRow>) {
    let v_o = params.obstacle_velocity_of(cp);
    let oc = cp.offset();
    let row = oc.transpose() * &cp.jacobian;
    out.push(InequalityRow {
        coefficients: row.iter().copied().collect(),
        lower: params.c + oc.dot(&v_o),
        upper: f64::INFINITY,
    });
}
