//! Fig. 5: the desired and simulated end-effector paths in 3D.

use super::chart::{self, Format};
use super::{PlotError, RunOutputs};
use crate::run::trace::col;
use plotters::prelude::*;
use std::path::Path;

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
    let (desired, actual) = (pts(col::DESIRED)?, pts(col::ACTUAL)?);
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
