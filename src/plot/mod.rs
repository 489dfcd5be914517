//! The paper's figures from a run's outputs (`trace.csv`, `summary.json`): path (Fig. 5),
//! tracking error (Fig. 6), clearance (Fig. 7), joint rates (Fig. 8), ½‖θ̇‖² (Fig. 9),
//! and solver iterations; plus overlays of several runs for scheme comparisons.

mod chart;
mod trace;

pub use chart::{Chart, Format, Series, render};
pub use trace::{PlotError, Trace};

use crate::control::FAR;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// A run's outputs, read back.
#[derive(Debug, Clone)]
pub struct RunOutputs {
    /// The per-step trace.
    pub trace: Trace,
    /// summary.json as JSON.
    pub summary: serde_json::Value,
}

impl RunOutputs {
    /// Reads `DIR/trace.csv` and `DIR/summary.json`.
    pub fn read(dir: &Path) -> Result<RunOutputs, PlotError> {
        let trace = Trace::read(&dir.join("trace.csv"))?;
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path).map_err(|e| PlotError::Io {
            path: path.clone(),
            message: format!("cannot read: {e}"),
        })?;
        let summary = serde_json::from_str(&text).map_err(|e| PlotError::Format {
            path: path.clone(),
            line: e.line(),
            message: format!("{e}; expected the summary.json of `clearance run`"),
        })?;
        Ok(RunOutputs { trace, summary })
    }

    /// The controller's safety margin [m].
    pub fn safety_margin(&self) -> Option<f64> {
        self.summary.get("safety_margin").and_then(|v| v.as_f64())
    }

    fn col(&self, name: &str) -> Result<&[f64], PlotError> {
        self.trace.column(name).ok_or_else(|| PlotError::Format {
            path: PathBuf::from("trace.csv"),
            line: 1,
            message: format!("no column '{name}'; expected the trace.csv of `clearance run`"),
        })
    }

    fn xy(&self, y: &str, scale: f64) -> Result<Vec<(f64, f64)>, PlotError> {
        let t = self.col("time")?;
        Ok(t.iter()
            .zip(self.col(y)?)
            .map(|(a, b)| (*a, b * scale))
            .collect())
    }
}

fn series(label: &str, points: Vec<(f64, f64)>, color: usize, thin: bool) -> Series {
    Series {
        label: label.to_string(),
        points,
        color,
        thin,
    }
}

/// Clearance points below [`FAR`] (farther means "no obstacle in range").
fn near(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.into_iter().filter(|p| p.1 < FAR * 0.99).collect()
}

/// One trace column (times `scale`) over time, one line per run.
fn time_chart(
    runs: &[(&str, &RunOutputs)],
    column: &str,
    scale: f64,
    title: &str,
    y_label: &str,
) -> Result<Chart, PlotError> {
    let mut s = Vec::new();
    for (i, (label, r)) in runs.iter().enumerate() {
        s.push(series(label, r.xy(column, scale)?, i, false));
    }
    Ok(Chart {
        title: title.into(),
        x_label: "time [s]".into(),
        y_label: y_label.into(),
        series: s,
        hlines: vec![],
    })
}

/// Fig. 6: tracking error [mm] over time.
pub fn tracking_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    time_chart(
        runs,
        "tracking_error",
        1e3,
        "Tracking error |rd − re| (Fig. 6)",
        "tracking error [mm]",
    )
}

/// Fig. 7: clearance per obstacle [m] (one run), or the smallest over obstacles (overlay).
pub fn clearance_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    let mut s = Vec::new();
    let mut margin = None;
    for (i, (label, r)) in runs.iter().enumerate() {
        margin = margin.or(r.safety_margin());
        let names = r.trace.named("clearance_");
        if runs.len() == 1 {
            for (k, (col, obstacle)) in names.iter().enumerate() {
                s.push(series(
                    &format!("clearance to {obstacle}"),
                    near(r.xy(col, 1.0)?),
                    k,
                    false,
                ));
            }
        } else {
            let t = r.col("time")?;
            let mut min = vec![FAR; t.len()];
            for (col, _) in &names {
                for (m, v) in min.iter_mut().zip(r.col(col)?) {
                    *m = m.min(*v);
                }
            }
            s.push(series(
                label,
                near(t.iter().copied().zip(min).collect()),
                i,
                false,
            ));
        }
    }
    Ok(Chart {
        title: "Clearance: link surface to obstacle (Fig. 7)".into(),
        x_label: "time [s]".into(),
        y_label: "clearance [m]".into(),
        series: s,
        hlines: margin
            .map(|m| vec![("safety margin".to_string(), m)])
            .unwrap_or_default(),
    })
}

/// Fig. 8: joint rates measured on the multibody (dark) and commanded (pale).
pub fn joint_rate_chart(r: &RunOutputs) -> Result<Chart, PlotError> {
    let mut s = Vec::new();
    for (j, col) in r.trace.indexed("qdot").iter().enumerate() {
        s.push(series(&format!("θ̇{}", j + 1), r.xy(col, 1.0)?, j, false));
        s.push(series(
            &format!("θ̇{} commanded", j + 1),
            r.xy(&format!("qdot_cmd{j}"), 1.0)?,
            j,
            true,
        ));
    }
    Ok(Chart {
        title: "Joint rates: measured (dark), commanded (pale) (Fig. 8)".into(),
        x_label: "time [s]".into(),
        y_label: "joint rate [rad/s]".into(),
        series: s,
        hlines: vec![],
    })
}

/// Fig. 9: the QP's objective ½‖θ̇‖² over time.
pub fn objective_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    time_chart(
        runs,
        "objective",
        1.0,
        "Objective ½‖θ̇‖² of the commanded rates (Fig. 9)",
        "½‖θ̇‖² [rad²/s²]",
    )
}

/// Solver iterations per control step.
pub fn iterations_chart(runs: &[(&str, &RunOutputs)]) -> Result<Chart, PlotError> {
    time_chart(
        runs,
        "iterations",
        1.0,
        "Solver iterations per control step",
        "iterations [-]",
    )
}

/// Fig. 5: desired and simulated end-effector paths in 3D (projected).
pub fn render_path(r: &RunOutputs, path: &Path, format: Format) -> Result<(), PlotError> {
    chart::register_font();
    let pts = |p: &str| -> Result<Vec<(f64, f64, f64)>, PlotError> {
        let (x, y, z) = (
            r.col(&format!("{p}_x"))?,
            r.col(&format!("{p}_y"))?,
            r.col(&format!("{p}_z"))?,
        );
        Ok((0..x.len()).map(|k| (x[k], y[k], z[k])).collect())
    };
    let (desired, actual) = (pts("rd")?, pts("re")?);
    let range = |k: usize| {
        let vals = desired.iter().chain(&actual).map(|p| [p.0, p.1, p.2][k]);
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let pad = ((hi - lo) * 0.1).max(0.01);
        (lo - pad)..(hi + pad)
    };
    let err = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, plotters::coord::Shift>,
        ranges: [std::ops::Range<f64>; 3],
        desired: &[(f64, f64, f64)],
        actual: &[(f64, f64, f64)],
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        // plotters' vertical axis is its y: world z goes up, world y goes in depth
        let [x, up, depth] = ranges;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "End-effector path [m]: desired and simulated (Fig. 5)",
                ("sans-serif", 22),
            )
            .margin(16)
            .build_cartesian_3d(x, up, depth)
            .map_err(|e| e.to_string())?;
        chart.with_projection(|mut p| {
            p.pitch = 0.45;
            p.yaw = 0.6;
            p.scale = 0.85;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .label_style(("sans-serif", 13))
            .x_labels(5)
            .y_labels(5)
            .z_labels(5)
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(
                desired.iter().map(|p| (p.0, p.2, p.1)),
                chart::color(1).stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label("desired rd")
            .legend(|(px, py)| {
                PathElement::new(
                    vec![(px, py), (px + 18, py)],
                    chart::color(1).stroke_width(2),
                )
            });
        chart
            .draw_series(LineSeries::new(
                actual.iter().map(|p| (p.0, p.2, p.1)),
                chart::color(0).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?
            .label("simulated re")
            .legend(|(px, py)| {
                PathElement::new(
                    vec![(px, py), (px + 18, py)],
                    chart::color(0).stroke_width(2),
                )
            });
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())
    }
    let ranges = [range(0), range(2), range(1)];
    match format {
        Format::Svg => draw(
            SVGBackend::new(path, chart::SIZE).into_drawing_area(),
            ranges,
            &desired,
            &actual,
        ),
        Format::Png => draw(
            BitMapBackend::new(path, chart::SIZE).into_drawing_area(),
            ranges,
            &desired,
            &actual,
        ),
    }
    .map_err(err)
}

/// Writes every figure of one run into `dir`; returns the files written.
pub fn plot_run(dir: &Path, format: Format) -> Result<Vec<PathBuf>, PlotError> {
    let r = RunOutputs::read(dir)?;
    let one = [("run", &r)];
    let ext = format.ext();
    let mut out = Vec::new();
    let p = dir.join(format!("fig5_path.{ext}"));
    render_path(&r, &p, format)?;
    out.push(p);
    let charts = [
        ("fig6_tracking_error", tracking_chart(&one)?),
        ("fig7_clearance", clearance_chart(&one)?),
        ("fig8_joint_rates", joint_rate_chart(&r)?),
        ("fig9_objective", objective_chart(&one)?),
        ("iterations", iterations_chart(&one)?),
    ];
    for (name, c) in charts {
        let p = dir.join(format!("{name}.{ext}"));
        render(&c, &p, format)?;
        out.push(p);
    }
    Ok(out)
}
