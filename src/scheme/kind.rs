//! The schemes by name: which rows a critical point contributes.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How critical points constrain the joint rates: eq. (5), (6), (2), the velocity
/// damper, or not at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Eq. (5), the paper's: (C − O)ᵀ(Jc θ̇ − vO) ≥ c, one row per point.
    Inequality,
    /// Eq. (6), Zhang & Wang 2004: sgn(C − O)ₖ (Jc θ̇ − vO)ₖ ≥ 0, three rows per point.
    Sign,
    /// Eq. (2): Jc θ̇ = ṙc, an escape velocity along OC, three equality rows per point.
    Equality,
    /// The velocity damper (Faverjon & Tournassoud 1987, as NEO and mink use it):
    /// nᵀ(Jc θ̇ − vO) ≥ −ξ (d − d_s)/(d_i − d_s), one row per point within d_i.
    Damper,
    /// Tracking only: obstacles are ignored.
    None,
}

impl Scheme {
    /// All schemes, in CLI order.
    pub const ALL: [Scheme; 5] = [
        Scheme::Inequality,
        Scheme::Damper,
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
            Scheme::Damper => "damper",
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
                let names: Vec<&str> = Scheme::ALL.iter().map(|k| k.name()).collect();
                format!(
                    "unknown scheme '{s}'; expected one of: {}",
                    names.join(", ")
                )
            })
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
