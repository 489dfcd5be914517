//! Eq. (6), Zhang & Wang 2004: sgn(C − O)ₖ (Jc θ̇ − vO)ₖ ≥ 0 for k = x, y, z, so ṙC
//! stays in the octant pointing away from O.

use super::{CriticalPoint, InequalityRow, SchemeParams};

/// Up to three rows of eq. (6); an axis along which C − O is exactly 0 gives none.
pub(super) fn rows(cp: &CriticalPoint, params: &SchemeParams, out: &mut Vec<InequalityRow>) {
    let v_o = params.obstacle_velocity_of(cp);
    let oc = cp.offset();
    for k in 0..3 {
        let sg = if oc[k] > 0.0 {
            1.0
        } else if oc[k] < 0.0 {
            -1.0
        } else {
            continue;
        };
        out.push(InequalityRow {
            coefficients: cp.jacobian.row(k).iter().map(|v| sg * v).collect(),
            lower: sg * v_o[k],
            upper: f64::INFINITY,
        });
    }
}
