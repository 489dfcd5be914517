//! The run's timeline as the playback page draws it under its slider and `clearance
//! plot` under Fig. 7: a strip of three rows — the main QP's status, the safe action,
//! contact — and a mark per event. One home for its colours and its marks' words.

use crate::run::{Event, What, describe, short};
use serde::Serialize;

/// Colour of each main-QP status (trace.csv's `status`; `start`: the t = 0 row).
pub const STATUS_COLORS: [(&str, &str); 5] = [
    ("solved", "#A1D99B"),
    ("infeasible", "#FD8D3C"),
    ("not_converged", "#E6AB02"),
    ("not_built", "#969696"),
    ("start", "#DDDDDD"),
];

/// Colour of each safe action (trace.csv's `safe_action`), from none to the last resort.
pub const ACTION_COLORS: [(&str, &str); 5] = [
    ("none", "#F0F0F0"),
    ("track", "#9ECAE1"),
    ("avoid", "#4292C6"),
    ("relax", "#8C6BB1"),
    ("hold", "#252525"),
];

/// A touching step (and a contact's mark).
// Hidden from the docs (not library API): outside its module only tests/plot.rs uses it.
#[doc(hidden)]
pub const CONTACT_COLOR: &str = "#DD0000";
/// A pair entering the safety margin (the obstacle green of the page).
// Hidden from the docs (not library API): outside its module only tests/plot.rs uses it.
#[doc(hidden)]
pub const MARGIN_COLOR: &str = "#2E8B57";
/// A self pair entering the margin.
pub const SELF_MARGIN_COLOR: &str = "#AA00AA";
/// The main QP no longer solved, or a safe action taken.
pub const UNSOLVED_COLOR: &str = "#D9480F";
/// Every other event.
pub const OTHER_COLOR: &str = "#555555";

fn lookup(table: &[(&str, &'static str)], key: &str) -> Option<&'static str> {
    table.iter().find(|(k, _)| *k == key).map(|(_, c)| *c)
}

/// The colour of a status word, if it is one.
// Hidden from the docs (not library API): outside its module only tests/plot.rs uses it.
#[doc(hidden)]
pub fn status_color(status: &str) -> Option<&'static str> {
    lookup(&STATUS_COLORS, status)
}

/// The colour of a safe-action word, if it is one.
// Hidden from the docs (not library API): outside its module only tests/plot.rs uses it.
#[doc(hidden)]
pub fn action_color(action: &str) -> Option<&'static str> {
    lookup(&ACTION_COLORS, action)
}

/// The colour of an event's mark.
pub fn mark_color(what: &What) -> &'static str {
    match what {
        What::ContactBegin { .. } | What::SelfContactBegin { .. } | What::Diverged => CONTACT_COLOR,
        What::MarginEnter { .. } => MARGIN_COLOR,
        What::SelfMarginEnter { .. } => SELF_MARGIN_COLOR,
        What::Unsolved { .. } | What::SafeAction { .. } => UNSOLVED_COLOR,
        _ => OTHER_COLOR,
    }
}

/// `#RRGGBB` as (r, g, b).
pub fn rgb(hex: &str) -> (u8, u8, u8) {
    let c = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).unwrap_or(0);
    (c(1), c(3), c(5))
}

/// One event as the page shows it.
#[derive(Debug, Clone, Serialize)]
pub struct Mark {
    /// Simulated time \[s\].
    pub time: f64,
    /// events.jsonl's `kind`.
    pub kind: &'static str,
    /// The mark's label ([`short`]).
    pub short: String,
    /// The story's line ([`describe`]).
    pub text: String,
    /// The mark's colour.
    pub color: &'static str,
}

/// The marks of `events`, in their order.
pub fn marks(events: &[Event]) -> Vec<Mark> {
    events
        .iter()
        .map(|e| Mark {
            time: e.time,
            kind: e.what.kind(),
            short: short(&e.what),
            text: describe(e).trim_start().to_string(),
            color: mark_color(&e.what),
        })
        .collect()
}

/// The page's timeline: the marks (`None`: the run folder has no events.jsonl) and the
/// strip's colours.
#[derive(Debug, Clone, Serialize)]
pub struct PageTimeline {
    /// The events' marks, or `None` without events.jsonl.
    pub events: Option<Vec<Mark>>,
    /// Status word → colour.
    pub status: Vec<(&'static str, &'static str)>,
    /// Safe-action word → colour.
    pub safe_action: Vec<(&'static str, &'static str)>,
    /// Contact colour.
    pub contact: &'static str,
}

impl PageTimeline {
    /// The timeline of `events` (`None`: no events.jsonl).
    pub fn new(events: Option<&[Event]>) -> PageTimeline {
        PageTimeline {
            events: events.map(marks),
            status: STATUS_COLORS.to_vec(),
            safe_action: ACTION_COLORS.to_vec(),
            contact: CONTACT_COLOR,
        }
    }
}
