//! Line charts drawn with plotters to SVG or PNG: one function for every 2D figure,
//! so all share fonts, sizes and labelling.

use super::PlotError;
use super::png_text::{FONT, PngBackend};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// Output format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Vector graphics; text stays text.
    Svg,
    /// Bitmap, text drawn with the bundled DejaVu Sans (combining marks over their
    /// letter).
    Png,
}

impl Format {
    /// File extension.
    pub fn ext(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// Figure size in pixels.
pub(crate) const SIZE: (u32, u32) = (900, 560);

/// The bundled font (DejaVu Sans; licence in assets/), registered once, so PNG text is
/// the same on every machine and no system font is looked up.
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled file is a valid TTF; a failure would show as missing text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One line of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text; empty for no entry of its own (its colour or style is keyed
    /// elsewhere).
    pub label: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Palette index.
    pub color: usize,
    /// Drawn dashed (e.g. a command next to its solid measurement).
    pub dashed: bool,
    /// Drawn half transparent, so a dashed line over it stays visible where they meet.
    pub pale: bool,
    /// Vertical interval bars (x, low, high) in the series' colour, e.g. a rate's 95 %
    /// confidence interval at each point; empty for none.
    pub intervals: Vec<(f64, f64, f64)>,
}

/// Dash and gap lengths of a dashed series [px].
pub(crate) const DASH: (u32, u32) = (5, 4);

/// A 2D line chart.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title on top.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Horizontal reference lines (label, y), e.g. the safety margin.
    pub hlines: Vec<(String, f64)>,
    /// Legend entries for a line style alone, drawn black: (text, dashed), e.g.
    /// ("measured", false) and ("commanded", true).
    pub keys: Vec<(String, bool)>,
}

/// A colour of the palette (Tableau 10: distinct for up to 10 lines).
pub(crate) fn color(i: usize) -> RGBColor {
    const P: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = P[i % P.len()];
    RGBColor(r, g, b)
}

fn bounds(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &chart.series {
        for &(a, b) in &s.points {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
        for &(a, lo, hi) in &s.intervals {
            if a.is_finite() && lo.is_finite() && hi.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(lo), y.1.max(hi));
            }
        }
    }
    for (_, h) in &chart.hlines {
        y = (y.0.min(*h), y.1.max(*h));
    }
    if !x.0.is_finite() {
        x = (0.0, 1.0);
    }
    if !y.0.is_finite() {
        y = (0.0, 1.0);
    }
    if x.1 <= x.0 {
        x.1 = x.0 + 1.0;
    }
    let pad = if y.1 > y.0 {
        0.05 * (y.1 - y.0)
    } else {
        y.0.abs().max(1.0) * 0.1
    };
    (x, (y.0 - pad, y.1 + pad))
}

fn draw<'a, DB: DrawingBackend + 'a>(
    root: &'a DrawingArea<DB, Shift>,
    chart: &Chart,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // a legend's line sample: solid, or two dashes
    let key = |c: RGBColor, dashed: bool| {
        let style = c.stroke_width(2);
        let (a, b) = if dashed { (7, 11) } else { (18, 0) };
        move |(px, py): (i32, i32)| {
            EmptyElement::at((px, py))
                + PathElement::new(vec![(0, 0), (a, 0)], style)
                + PathElement::new(vec![(b, 0), (18, 0)], style)
        }
    };
    let (x, y) = bounds(chart);
    let mut b = ChartBuilder::on(root);
    b.caption(&chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(76);
    let mut ctx = b
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(|e| e.to_string())?;
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for (label, h) in &chart.hlines {
        let style = ShapeStyle::from(&BLACK).stroke_width(1);
        ctx.draw_series(DashedLineSeries::new(
            vec![(x.0, *h), (x.1, *h)],
            6,
            4,
            style,
        ))
        .map_err(|e| e.to_string())?
        .label(label.clone())
        .legend(key(BLACK, true));
    }
    for s in &chart.series {
        let c = color(s.color);
        let stroke = c.mix(if s.pale { 0.5 } else { 1.0 }).stroke_width(1);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect();
        // width 1: plotters' wide lines grow miter spikes at sharp reversals
        let drawn = if s.dashed {
            ctx.draw_series(DashedLineSeries::new(pts, DASH.0, DASH.1, stroke))
        } else {
            ctx.draw_series(LineSeries::new(pts, stroke))
        }
        .map_err(|e| e.to_string())?;
        if !s.label.is_empty() {
            drawn.label(s.label.clone()).legend(key(c, s.dashed));
        }
        // interval bars with caps 1 % of the x range wide
        let cap = 0.01 * (x.1 - x.0);
        let bars = s
            .intervals
            .iter()
            .filter(|(a, lo, hi)| a.is_finite() && lo.is_finite() && hi.is_finite())
            .flat_map(|&(a, lo, hi)| {
                [
                    PathElement::new(vec![(a, lo), (a, hi)], stroke),
                    PathElement::new(vec![(a - cap, lo), (a + cap, lo)], stroke),
                    PathElement::new(vec![(a - cap, hi), (a + cap, hi)], stroke),
                ]
            });
        ctx.draw_series(bars).map_err(|e| e.to_string())?;
    }
    for (text, dashed) in &chart.keys {
        // an empty series: a legend entry only
        ctx.draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(|e| e.to_string())?
            .label(text.clone())
            .legend(key(BLACK, *dashed));
    }
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// Renders `chart` to `path` in `format`.
pub fn render(chart: &Chart, path: &Path, format: Format) -> Result<(), PlotError> {
    register_font();
    let err = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    match format {
        Format::Svg => draw(&SVGBackend::new(path, SIZE).into_drawing_area(), chart).map_err(err),
        Format::Png => draw(
            &PngBackend(BitMapBackend::new(path, SIZE)).into_drawing_area(),
            chart,
        )
        .map_err(err),
    }
}
