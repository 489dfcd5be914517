//! `playback.html`: one self-contained page (three.js vendored from the npm package
//! `three` 0.187.0, MIT; the run's playback inlined) that plays a run back offline.

use crate::run::Playback;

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

/// The page for `playback`.
pub fn html(playback: &Playback) -> String {
    let data = serde_json::to_string(playback).expect("a playback serializes");
    let parts: [(&str, String); 5] = [
        ("__TITLE__", html_escape(&playback.world)),
        ("__DATA__", script_safe(&data)),
        ("__THREE_CORE__", script_safe(THREE_CORE)),
        ("__THREE_MODULE__", script_safe(THREE_MODULE)),
        ("__ORBIT_CONTROLS__", script_safe(ORBIT_CONTROLS)),
    ];
    // One pass over the template: substituted text is never searched again.
    let mut out = String::with_capacity(TEMPLATE.len() + data.len() + 2_300_000);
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
