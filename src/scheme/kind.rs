//! The schemes by name: which rows a critical point contributes.

use serde::{Deserialize, Serialize};

named_enum! {
    /// How critical points constrain the joint rates: eq. (5), (6), (2), the velocity
    /// damper, or not at all.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    pub enum Scheme("scheme") {
        /// Eq. (5), the paper's: (C − O)ᵀ(Jc θ̇ − vO) ≥ c, one row per point (the
        /// world-file default).
        #[default]
        Inequality = "inequality",
        /// The velocity damper (Faverjon & Tournassoud 1987, as NEO and mink use it):
        /// nᵀ(Jc θ̇ − vO) ≥ −ξ (d − d_s)/(d_i − d_s), one row per point within d_i.
        Damper = "damper",
        /// Eq. (6), Zhang & Wang 2004: sgn(C − O)ₖ (Jc θ̇ − vO)ₖ ≥ 0, three rows per point.
        Sign = "sign",
        /// Eq. (2): Jc θ̇ = ṙc, an escape velocity along OC, three equality rows per point.
        Equality = "equality",
        /// Tracking only: obstacles are ignored.
        None = "none",
    }
}
