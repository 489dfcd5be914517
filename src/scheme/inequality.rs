//! Eq. (5), the paper's row: (C − O)ᵀ(Jc θ̇ − vO) ≥ c, one row per critical point; with
//! smooth activation c becomes ρ times the damper rate, continuous in the clearance.

use super::{Activation, CriticalPoint, InequalityRow, Scheme, SchemeParams};

/// The row of eq. (5) with C − O = ρ n, ρ = |OC| measured from the link's axis.
pub(super) fn rows(cp: &CriticalPoint, params: &SchemeParams, out: &mut Vec<InequalityRow>) {
    let v_o = params.obstacle_velocity_of(cp);
    let oc = cp.offset();
    let row = oc.transpose() * &cp.jacobian;
    let rhs = match params.activation {
        Activation::Step => params.c,
        // ρ ḋ ≥ ρ·(−ξ (d − d_s)/(d_m − d_s)), in eq. (5)'s units (ρ = |OC|).
        Activation::Smooth => oc.norm() * params.damper_rate(Scheme::Inequality, cp.distance),
    };
    out.push(InequalityRow {
        coefficients: row.iter().copied().collect(),
        lower: rhs + oc.dot(&v_o),
        upper: f64::INFINITY,
    });
}
