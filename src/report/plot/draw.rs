//! Line charts drawn with plotters to SVG or PNG: one function for every 2D figure,
//! so all share fonts, sizes and labelling.

use super::PlotError;
use super::chart::{Chart, Format};
use super::png_text::{FONT, PngBackend};
use super::strip::{KeyItem, Strip};
use crate::report::timeline::{CONTACT_COLOR, rgb};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::Once;

/// Figure size in pixels.
pub(crate) const SIZE: (u32, u32) = (900, 560);

/// Height of a timeline strip under a chart [px].
pub(crate) const STRIP_HEIGHT: u32 = 128;

/// Margin around a chart, and its y label area [px]: the plot area starts at
/// `MARGIN + Y_LABEL_AREA` from the left and ends `MARGIN` from the right.
const MARGIN: u32 = 12;
const Y_LABEL_AREA: u32 = 76;

/// The bundled font (DejaVu Sans; licence in assets/), registered once, so PNG text is
/// the same on every machine and no system font is looked up.
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled file is a valid TTF; a failure would show as missing text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Opacity of a chart's shaded intervals (contact).
pub(crate) const SHADE_OPACITY: f64 = 0.2;

/// Dash and gap lengths of a dashed series [px].
pub(crate) const DASH: (u32, u32) = (5, 4);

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
    if chart.integer_y {
        // a count from 0, at least to 1
        y = (y.0.min(0.0).floor(), y.1.max(1.0).ceil());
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

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &Chart,
    strip: Option<&Strip>,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (x, y) = bounds(chart);
    match strip {
        None => draw_chart(root, chart, x, y)?,
        Some(s) => {
            let (top, bottom) = root.split_vertically(SIZE.1);
            draw_chart(&top, chart, x, y)?;
            draw_strip(&bottom, s, x)?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

fn draw_chart<'a, DB: DrawingBackend + 'a>(
    root: &'a DrawingArea<DB, Shift>,
    chart: &Chart,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<(), String> {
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
    let mut b = ChartBuilder::on(root);
    b.caption(&chart.title, ("sans-serif", 22))
        .margin(MARGIN)
        .x_label_area_size(44)
        .y_label_area_size(Y_LABEL_AREA);
    let mut ctx = b
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(|e| e.to_string())?;
    let mut mesh = ctx.configure_mesh();
    mesh.x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235));
    let whole = |v: &f64| format!("{v:.0}");
    if chart.integer_y {
        // at most as many ticks as whole numbers in range: plotters' steps (1, 2, 5 × 10^k)
        // are then whole numbers
        let wholes = (y.1.floor() - y.0.ceil()).max(0.0) as usize + 1;
        mesh.y_labels(wholes.clamp(2, 10)).y_label_formatter(&whole);
    }
    mesh.draw().map_err(|e| e.to_string())?;
    if !chart.shaded.is_empty() {
        // behind the lines; an interval shorter than a pixel is drawn a pixel wide
        let px = (x.1 - x.0) / f64::from(root.dim_in_pixel().0.max(1));
        let fill = color_of(CONTACT_COLOR).mix(SHADE_OPACITY).filled();
        ctx.draw_series(
            chart
                .shaded
                .iter()
                .map(|&(a, b)| Rectangle::new([(a, y.0), (b.max(a + px), y.1)], fill)),
        )
        .map_err(|e| e.to_string())?
        .label(chart.shaded_label.clone())
        .legend(move |(px, py)| Rectangle::new([(px, py - 5), (px + 18, py + 5)], fill));
    }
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
    Ok(())
}

fn color_of(hex: &str) -> RGBColor {
    let (r, g, b) = rgb(hex);
    RGBColor(r, g, b)
}

/// The strip under a chart over the same time axis `x` (same margins, so a time sits
/// at the same pixel column): mark labels in two lanes, then the rows, then the key.
fn draw_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    strip: &Strip,
    x: (f64, f64),
) -> Result<(), String> {
    const LANE: f64 = 13.0; // mark label lanes [px]
    const ROWS_TOP: f64 = 30.0;
    const ROW: f64 = 14.0;
    let h = f64::from(STRIP_HEIGHT);
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut b = ChartBuilder::on(area);
    b.margin_left(MARGIN)
        .margin_right(MARGIN)
        .y_label_area_size(Y_LABEL_AREA);
    let mut ctx = b.build_cartesian_2d(x.0..x.1, 0.0..h).map_err(e)?;
    // y in pixels from the strip's top; one pixel of time
    let y = |p: f64| h - p;
    let width = f64::from(area.dim_in_pixel().0 - 2 * MARGIN - Y_LABEL_AREA);
    let px = (x.1 - x.0) / width.max(1.0);
    let grey = RGBColor(90, 90, 90);
    let rows_bottom = ROWS_TOP + strip.rows.len() as f64 * ROW;
    for (i, (name, spans)) in strip.rows.iter().enumerate() {
        let top = ROWS_TOP + i as f64 * ROW;
        let bottom = top + ROW - 2.0;
        ctx.draw_series(std::iter::once(Rectangle::new(
            [(x.0, y(top)), (x.1, y(bottom))],
            RGBColor(246, 246, 246).filled(),
        )))
        .map_err(e)?;
        // a step shorter than a pixel is drawn a pixel wide
        ctx.draw_series(spans.iter().map(|(a, b, c)| {
            Rectangle::new(
                [(*a, y(top)), (b.max(a + px), y(bottom))],
                color_of(c).filled(),
            )
        }))
        .map_err(e)?;
        area.draw(&Text::new(
            name.clone(),
            ((MARGIN + Y_LABEL_AREA - 6) as i32, top as i32),
            ("sans-serif", 12)
                .into_font()
                .color(&grey)
                .pos(Pos::new(HPos::Right, VPos::Top)),
        ))
        .map_err(e)?;
    }
    // marks: a line through the rows, its label in the first lane (from the rows up)
    // with room (contacts placed first), on white over the other marks' lines
    let mut lanes: [Vec<(f64, f64)>; 2] = Default::default();
    let mut order: Vec<usize> = (0..strip.marks.len()).collect();
    order.sort_by_key(|&i| (strip.marks[i].1 != CONTACT_COLOR, i));
    // each mark's lane and its label's end, if it has one
    let mut placed: Vec<Option<(usize, f64)>> = vec![None; strip.marks.len()];
    for i in order {
        let (t, _, label) = &strip.marks[i];
        let end = t + (label.chars().count() as f64 * 6.2 + 6.0) * px;
        let lane = lanes
            .iter()
            .position(|taken| taken.iter().all(|(a, b)| end <= *a || *t >= *b));
        if let Some(l) = lane {
            lanes[l].push((*t, end));
            placed[i] = Some((l, end));
        }
    }
    let top = |lane: Option<usize>| {
        lane.map_or(ROWS_TOP - 6.0, |l| ROWS_TOP - 2.0 - (l + 1) as f64 * LANE)
    };
    for ((t, c, _), at) in strip.marks.iter().zip(&placed) {
        ctx.draw_series(std::iter::once(PathElement::new(
            vec![(*t, y(top(at.map(|p| p.0)))), (*t, y(rows_bottom - 2.0))],
            color_of(c).stroke_width(1),
        )))
        .map_err(e)?;
    }
    for ((t, c, label), at) in strip.marks.iter().zip(&placed) {
        let Some((lane, end)) = *at else { continue };
        let top = top(Some(lane));
        ctx.draw_series(std::iter::once(Rectangle::new(
            [(t + px, y(top)), (end - 3.0 * px, y(top + LANE - 1.0))],
            WHITE.filled(),
        )))
        .map_err(e)?;
        ctx.draw_series(std::iter::once(Text::new(
            label.clone(),
            (t + 2.0 * px, y(top)),
            ("sans-serif", 11).into_font().color(&color_of(c)),
        )))
        .map_err(e)?;
    }
    // the key, wrapped over lines
    let (left, right) = (
        (MARGIN + Y_LABEL_AREA) as i32,
        area.dim_in_pixel().0 as i32 - 12,
    );
    let (mut kx, mut ky) = (left, (rows_bottom + 6.0) as i32);
    let text_width = |s: &str| (s.chars().count() as f64 * 6.6) as i32;
    for item in &strip.key {
        let (swatch, text, mark) = match item {
            KeyItem::Label(t) => (None, t, false),
            KeyItem::Swatch(c, t) => (Some(color_of(c)), t, false),
            KeyItem::Mark(c, t) => (Some(color_of(c)), t, true),
        };
        let w = text_width(text) + if swatch.is_some() { 14 } else { 0 } + 12;
        if kx + w > right && kx > left {
            (kx, ky) = (left, ky + 16);
        }
        if let Some(c) = swatch {
            if mark {
                area.draw(&PathElement::new(
                    vec![(kx + 4, ky), (kx + 4, ky + 11)],
                    c.stroke_width(2),
                ))
                .map_err(e)?;
            } else {
                area.draw(&Rectangle::new(
                    [(kx, ky + 1), (kx + 10, ky + 11)],
                    c.filled(),
                ))
                .map_err(e)?;
            }
            kx += 14;
        }
        area.draw(&Text::new(
            text.clone(),
            (kx, ky),
            ("sans-serif", 12).into_font().color(&grey),
        ))
        .map_err(e)?;
        kx += text_width(text) + 12;
    }
    Ok(())
}

/// Renders `chart` to `path` in `format`.
pub fn render(chart: &Chart, path: &Path, format: Format) -> Result<(), PlotError> {
    render_with(chart, None, path, format)
}

/// Renders `chart` with a timeline `strip` under it (over the same time axis) to `path`.
pub fn render_with_strip(
    chart: &Chart,
    strip: &Strip,
    path: &Path,
    format: Format,
) -> Result<(), PlotError> {
    render_with(chart, Some(strip), path, format)
}

fn render_with(
    chart: &Chart,
    strip: Option<&Strip>,
    path: &Path,
    format: Format,
) -> Result<(), PlotError> {
    register_font();
    let err = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let size = match strip {
        Some(_) => (SIZE.0, SIZE.1 + STRIP_HEIGHT),
        None => SIZE,
    };
    match format {
        Format::Svg => draw(
            &SVGBackend::new(path, size).into_drawing_area(),
            chart,
            strip,
        ),
        Format::Png => draw(
            &PngBackend(BitMapBackend::new(path, size)).into_drawing_area(),
            chart,
            strip,
        ),
    }
    .map_err(err)
}
