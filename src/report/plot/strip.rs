//! The run's timeline strip under Fig. 7, the one the playback page draws under its
//! slider: a row for the main QP's status, one for the safe action and one for contact,
//! each step coloured over the step it acted on, and marks where a pair entered the
//! margin or a contact began (from events.jsonl; without it, from the trace's clearance
//! and contacts columns).

use super::{PlotError, RunOutputs};
use crate::report::timeline::{
    ACTION_COLORS, CONTACT_COLOR, MARGIN_COLOR, STATUS_COLORS, action_color, mark_color,
    status_color,
};
use crate::run::trace::col;
use crate::run::{What, short};
use std::collections::BTreeSet;

/// One entry of the strip's key.
#[derive(Debug, Clone, PartialEq)]
pub enum KeyItem {
    /// A word before a group (e.g. "QP:").
    Label(String),
    /// A colour swatch and its meaning.
    Swatch(String, String),
    /// A mark's colour and its meaning.
    Mark(String, String),
}

/// Spans of a row: from \[s\], to \[s\], `#RRGGBB`.
pub type Spans = Vec<(f64, f64, String)>;

/// A timeline strip: rows of coloured spans over time and marks at moments.
#[derive(Debug, Clone, Default)]
pub struct Strip {
    /// Rows, top to bottom: the row's name and its spans (from \[s\], to \[s\], `#RRGGBB`).
    pub rows: Vec<(String, Spans)>,
    /// Marks: time \[s\], `#RRGGBB`, label.
    pub marks: Vec<(f64, String, String)>,
    /// The key drawn under it.
    pub key: Vec<KeyItem>,
}

/// Consecutive steps of one colour as spans: step k (its trace row at `t[k]`) acted over
/// `t[k−1]..t[k]`; the t = 0 row (`start`) has no step.
fn spans(t: &[f64], colors: &[Option<&'static str>]) -> Spans {
    let mut out: Spans = Vec::new();
    for k in 1..t.len() {
        let Some(c) = colors[k] else { continue };
        match out.last_mut() {
            Some(last) if last.2 == c && last.1 == t[k - 1] => last.1 = t[k],
            _ => out.push((t[k - 1], t[k], c.to_string())),
        }
    }
    out
}

/// The obstacle of each contact in a trace `contacts` cell (`LINK/SHAPE:OBSTACLE;…`).
fn touched(cell: &str) -> BTreeSet<String> {
    cell.split(';')
        .filter(|c| !c.is_empty())
        .map(|c| c.rsplit_once(':').map_or(c, |(_, o)| o).to_string())
        .collect()
}

/// The strip of one run.
pub fn run_strip(r: &RunOutputs) -> Result<Strip, PlotError> {
    let t = r.col(col::TIME)?;
    let n = t.len();
    let words = |name: &str| r.trace.text(name).map(<[String]>::to_vec);
    let status = words(col::STATUS).unwrap_or_default();
    let action = words(col::SAFE_ACTION).unwrap_or_default();
    let contacts = words(col::CONTACTS).unwrap_or_default();
    fn at(v: &[String], k: usize) -> &str {
        v.get(k).map_or("", String::as_str)
    }
    let status_colors: Vec<_> = (0..n).map(|k| status_color(at(&status, k))).collect();
    let action_colors: Vec<_> = (0..n)
        .map(|k| match at(&action, k) {
            "none" => None,
            a => action_color(a),
        })
        .collect();
    let contact_colors: Vec<_> = (0..n)
        .map(|k| (!at(&contacts, k).is_empty()).then_some(CONTACT_COLOR))
        .collect();
    let rows = vec![
        ("QP".to_string(), spans(t, &status_colors)),
        ("safe action".to_string(), spans(t, &action_colors)),
        ("contact".to_string(), spans(t, &contact_colors)),
    ];
    let mut marks: Vec<(f64, String, String)> = Vec::new();
    match &r.events {
        Some(events) => {
            for e in events {
                if matches!(
                    e.what,
                    What::MarginEnter { .. }
                        | What::SelfMarginEnter { .. }
                        | What::ContactBegin { .. }
                        | What::SelfContactBegin { .. }
                        | What::Diverged
                ) {
                    marks.push((e.time, mark_color(&e.what).into(), short(&e.what)));
                }
            }
        }
        None => {
            // from the trace alone: an obstacle's clearance crossing below the margin,
            // an obstacle newly touched
            let margin = r.safety_margin().unwrap_or(0.0);
            for (column, obstacle) in r.trace.named(col::CLEARANCE) {
                let d = r.col(&column)?;
                for k in 0..n {
                    if d[k] < margin && (k == 0 || d[k - 1] >= margin) {
                        marks.push((t[k], MARGIN_COLOR.into(), format!("{obstacle} in margin")));
                    }
                }
            }
            let mut before = BTreeSet::new();
            for (k, &tk) in t.iter().enumerate() {
                let now = touched(at(&contacts, k));
                for o in now.difference(&before) {
                    marks.push((tk, CONTACT_COLOR.into(), format!("CONTACT {o}")));
                }
                before = now;
            }
        }
    }
    marks.sort_by(|a, b| a.0.total_cmp(&b.0));
    marks.dedup_by(|a, b| a.0 == b.0 && a.2 == b.2);
    let mut key = vec![KeyItem::Label("QP:".into())];
    key.extend(
        STATUS_COLORS
            .iter()
            .filter(|(k, _)| *k != col::START)
            .map(|(k, c)| KeyItem::Swatch(c.to_string(), k.replace('_', " "))),
    );
    key.push(KeyItem::Label("safe action:".into()));
    key.extend(
        ACTION_COLORS
            .iter()
            .filter(|(k, _)| *k != "none")
            .map(|(k, c)| KeyItem::Swatch(c.to_string(), k.to_string())),
    );
    key.push(KeyItem::Swatch(CONTACT_COLOR.into(), "contact".into()));
    key.push(KeyItem::Label("marks:".into()));
    key.push(KeyItem::Mark(
        MARGIN_COLOR.into(),
        "a pair enters the margin".into(),
    ));
    key.push(KeyItem::Mark(
        CONTACT_COLOR.into(),
        "a contact begins".into(),
    ));
    Ok(Strip { rows, marks, key })
}
