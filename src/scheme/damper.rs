//! The velocity damper (Faverjon & Tournassoud 1987): ḋ = nᵀ(Jc θ̇ − vO) ≥
//! −ξ (d − d_s)/(d_i − d_s), with vO (NEO's form) or without it (mink's), one row per point.

use super::{CriticalPoint, InequalityRow, Scheme, SchemeParams};

/// The damper row of one critical point.
pub(super) fn rows(cp: &CriticalPoint, params: &SchemeParams, out: &mut Vec<InequalityRow>) {
    let n = cp.normal.into_inner();
    let v_o = params.obstacle_velocity_of(cp);
    let row = n.transpose() * &cp.jacobian;
    out.push(InequalityRow {
        coefficients: row.iter().copied().collect(),
        lower: params.damper_rate(Scheme::Damper, cp.distance) + n.dot(&v_o),
        upper: f64::INFINITY,
    });
}
