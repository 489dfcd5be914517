//! Eq. (2): Jc θ̇ = ṙc, a prescribed escape velocity along OC, three equality rows.

use super::{CriticalPoint, EqualityRow, SchemeParams};

/// The three rows of eq. (2): ṙc = vO + n · escape_speed · (1 − d/margin), the speed
/// falling linearly from `escape_speed` at contact to 0 at the margin.
pub(super) fn rows(cp: &CriticalPoint, params: &SchemeParams, out: &mut Vec<EqualityRow>) {
    let v_o = params.obstacle_velocity_of(cp);
    let ramp = (1.0 - cp.distance.max(0.0) / params.safety_margin).clamp(0.0, 1.0);
    let rc = cp.normal.into_inner() * (params.escape_speed * ramp) + v_o;
    for k in 0..3 {
        out.push(EqualityRow {
            coefficients: cp.jacobian.row(k).iter().copied().collect(),
            rhs: rc[k],
        });
    }
}
