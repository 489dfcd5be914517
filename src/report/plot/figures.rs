//! The time-series figures: tracking error (Fig. 6), clearance (Fig. 7), joint rates
//! (Fig. 8), ½‖θ̇‖² (Fig. 9) and solver iterations, each for one run or an overlay.

use super::{Chart, PlotError, RunOutputs, Series};
use crate::control::FAR;
use crate::run::trace::col;

fn series(label: &str, points: Vec<(f64, f64)>, color: usize, dashed: bool) -> Series {
    Series {
        label: label.to_string(),
        points,
        color,
        dashed,
        pale: false,
        intervals: Vec::new(),
    }
}

/// Clearance points \[m\] below [`FAR`] (farther means "no obstacle in range"), in mm.
fn near_mm(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points
        .into_iter()
        .filter(|p| p.1 < FAR * 0.99)
        .map(|(t, d)| (t, 1e3 * d))
        .collect()
}

/// One trace column (times `scale`) over time, one line per run labelled as given;
/// from t = 0 for a measured column, from the first step for a command's (`steps`).
fn time_chart(
    runs: &[(&str, &RunOutputs)],
    (column, scale, steps): (&str, f64, bool),
    title: &str,
    y_label: &str,
) -> Result<Chart, PlotError> {
    let mut s = Vec::new();
    for (i, (label, r)) in runs.iter().enumerate() {
        let points = match steps {
            true => r.steps_xy(column, scale)?,
            false => r.xy(column, scale)?,
        };
        s.push(series(label, points, i, false));
    }
    Ok(Chart {
        title: title.into(),
        x_label: "time [s]".into(),
        y_label: y_label.into(),
        series: s,
        ..Chart::default()
    })
}

/// Fig. 6: tracking error \[mm\] over time.
pub fn tracking_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    time_chart(
        runs,
        (col::TRACKING_ERROR, 1e3, false),
        "Tracking error |rd − re| (Fig. 6)",
        "tracking error [mm]",
    )
}

/// The steps in contact of a run as time intervals (from, to): step k (its trace row at
/// `t[k]`) touched over `t[k−1]..t[k]` when its `contacts` cell (physics' contacts on the
/// simulated bodies) is not empty; consecutive steps are one interval.
fn contact_intervals(r: &RunOutputs) -> Result<Vec<(f64, f64)>, PlotError> {
    let t = r.col(col::TIME)?;
    let Some(contacts) = r.trace.text(col::CONTACTS) else {
        return Ok(Vec::new());
    };
    let mut out: Vec<(f64, f64)> = Vec::new();
    for k in 1..t.len().min(contacts.len()) {
        if contacts[k].is_empty() {
            continue;
        }
        match out.last_mut() {
            Some(last) if last.1 == t[k - 1] => last.1 = t[k],
            _ => out.push((t[k - 1], t[k])),
        }
    }
    Ok(out)
}

/// Fig. 7: clearance per obstacle and environment body \[mm\] (one run, its steps in
/// contact shaded and its scheme in the title), or the smallest over the obstacles
/// (overlay, one line per run; environment bodies, known from the playback, left out).
pub fn clearance_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    let mut s = Vec::new();
    let mut margin = None;
    let mut shaded = Vec::new();
    let mut title = "Clearance: link surface to obstacle (Fig. 7)".to_string();
    for (i, (label, r)) in runs.iter().enumerate() {
        margin = margin.or(r.safety_margin());
        let environment: Vec<&str> = r.playback.as_ref().map_or(Vec::new(), |p| {
            p.obstacles
                .iter()
                .filter(|o| o.environment)
                .map(|o| o.name.as_str())
                .collect()
        });
        let mut names = r.trace.named(col::CLEARANCE);
        if runs.len() == 1 {
            for (k, (col, obstacle)) in names.iter().enumerate() {
                let env = if environment.contains(&obstacle.as_str()) {
                    " (environment)"
                } else {
                    ""
                };
                s.push(series(
                    &format!("clearance to {obstacle}{env}"),
                    near_mm(r.xy(col, 1.0)?),
                    k,
                    false,
                ));
            }
            shaded = contact_intervals(r)?;
            if let Some(scheme) = r.summary.get("scheme").and_then(|v| v.as_str()) {
                title = format!("Clearance to each obstacle, scheme {scheme} (Fig. 7)");
            }
        } else {
            names.retain(|(_, o)| !environment.contains(&o.as_str()));
            let t = r.col(col::TIME)?;
            let mut min = vec![FAR; t.len()];
            for (col, _) in &names {
                for (m, v) in min.iter_mut().zip(r.col(col)?) {
                    *m = m.min(*v);
                }
            }
            s.push(series(
                label,
                near_mm(t.iter().copied().zip(min).collect()),
                i,
                false,
            ));
        }
    }
    Ok(Chart {
        title,
        x_label: "time [s]".into(),
        y_label: "clearance [mm]".into(),
        series: s,
        hlines: margin
            .map(|m| vec![("safety margin".to_string(), 1e3 * m)])
            .unwrap_or_default(),
        shaded_label: match shaded.is_empty() {
            true => String::new(),
            false => "contact (physics)".into(),
        },
        shaded,
        ..Chart::default()
    })
}

/// Fig. 8: joint rates measured on the multibody (solid, pale, from t = 0) and commanded
/// (dashed, from the first step), one colour per joint named as in the URDF.
pub fn joint_rate_chart(r: &RunOutputs) -> Result<Chart, PlotError> {
    let mut s = Vec::new();
    for (j, (column, name)) in r.trace.joints(col::JOINT_RATE).iter().enumerate() {
        s.push(Series {
            pale: true,
            ..series(name, r.xy(column, 1.0)?, j, false)
        });
        let commanded = col::joint(col::JOINT_RATE_COMMANDED, name);
        s.push(series("", r.steps_xy(&commanded, 1.0)?, j, true));
    }
    Ok(Chart {
        title: "Joint rates θ̇: measured (solid), commanded (dashed) (Fig. 8)".into(),
        x_label: "time [s]".into(),
        y_label: "joint rate θ̇ [rad/s]".into(),
        series: s,
        keys: vec![("measured".into(), false), ("commanded".into(), true)],
        ..Chart::default()
    })
}

/// Fig. 9: the QP's objective ½‖θ̇‖² over time.
pub fn objective_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    time_chart(
        runs,
        (col::OBJECTIVE, 1.0, true),
        "Objective ½‖θ̇‖² of the commanded rates (Fig. 9)",
        "½‖θ̇‖² [rad²/s²]",
    )
}

/// Solver iterations per control step.
pub fn iterations_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    Ok(Chart {
        integer_y: true,
        ..time_chart(
            runs,
            (col::ITERATIONS, 1.0, true),
            "Solver iterations per control step",
            "iterations [-]",
        )?
    })
}
