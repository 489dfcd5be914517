//! The judge's truth at one instant: the engine's exact snapshot of the simulated bodies
//! and what only the judge sees — the contacts and the forces through them. The
//! controller never receives this type, only the [`Sensed`] part after the sensors.

use crate::control::Sensed;

/// A link–obstacle touch: a signed distance ≤ 0, or a contact through which the engine
/// pushed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// Chain link index.
    pub link: usize,
    /// Index of the touching shape among the link's collision shapes.
    pub shape: usize,
    /// Obstacle index.
    pub obstacle: usize,
    /// Penetration depth \[m\] (≥ 0; 0 when the engine held the shapes apart).
    pub depth: f64,
    /// Contact force over the last step \[N\] (0 when only the distance showed it).
    pub force: f64,
}

/// Two links of the arm touching: signed distance ≤ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelfTouch {
    /// Chain index of the first link.
    pub link: usize,
    /// Index of the touching shape among `link`'s.
    pub shape: usize,
    /// Chain index of the second link.
    pub other: usize,
    /// Index of the touching shape among `other`'s.
    pub other_shape: usize,
    /// Penetration depth \[m\] (≥ 0).
    pub depth: f64,
}

/// One engine snapshot as the judge sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// What an exact sensor would report: joint states, poses and exact distances.
    pub exact: Sensed,
    /// Touching pairs, one entry per (link, shape, obstacle).
    pub touches: Vec<Touch>,
    /// Links of the arm touching each other.
    pub self_touches: Vec<SelfTouch>,
}

impl Truth {
    /// The first NaN or infinite value in the snapshot, named; `None` when all are finite.
    pub fn non_finite(&self) -> Option<String> {
        self.exact.non_finite().or_else(|| {
            self.touches
                .iter()
                .find(|t| !(t.depth.is_finite() && t.force.is_finite()))
                .map(|t| format!("contact of link {} with obstacle {}", t.link, t.obstacle))
        })
    }
}
