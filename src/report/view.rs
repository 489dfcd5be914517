//! `playback.html`: one self-contained page (three.js vendored from the npm package
//! `three` 0.187.0, MIT; the run's playback and its events inlined) that plays a run
//! back offline, with the run's timeline under the slider.

use super::timeline::PageTimeline;
use crate::run::{Event, Playback};

const TEMPLATE: &str = include_str!("../../assets/view.html");
const THREE_CORE: &str = include_str!("../../assets/three/three.core.js");
const THREE_MODULE: &str = include_str!("../../assets/three/three.module.js");
const ORBIT_CONTROLS: &str = include_str!("../../assets/three/OrbitControls.js");

/// Text safe inside a `<script>` element: no `</script` can close it early (JSON and
/// JavaScript read `<\/` as `</`).
fn script_safe(text: &str) -> String {
    text.replace("</script", "<\\/script")
        .replace("</SCRIPT", "<\\/SCRIPT")
}

fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page for `playback`, with the run's `events` (events.jsonl) as a timeline under
/// the slider; `None` (a run folder without events.jsonl): the page says so and shows
/// the frames' statuses alone.
pub fn html(playback: &Playback, events: Option<&[Event]>) -> String {
    let data = serde_json::to_string(playback).expect("a playback serializes");
    let timeline =
        serde_json::to_string(&PageTimeline::new(events)).expect("a timeline serializes");
    let parts: [(&str, String); 6] = [
        ("__TITLE__", html_escape(&playback.world)),
        ("__DATA__", script_safe(&data)),
        ("__TIMELINE__", script_safe(&timeline)),
        ("__THREE_CORE__", script_safe(THREE_CORE)),
        ("__THREE_MODULE__", script_safe(THREE_MODULE)),
        ("__ORBIT_CONTROLS__", script_safe(ORBIT_CONTROLS)),
    ];
    // One pass over the template: substituted text is never searched again.
    let mut out = String::with_capacity(TEMPLATE.len() + data.len() + timeline.len() + 2_300_000);
    let mut rest = TEMPLATE;
    while let Some((at, (marker, value))) = parts
        .iter()
        .filter_map(|p| rest.find(p.0).map(|i| (i, p)))
        .min_by_key(|(i, _)| *i)
    {
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + marker.len()..];
    }
    out.push_str(rest);
    out
}
