//! Fig. 5: the desired and simulated end-effector paths, the arm at a few instants and
//! the obstacles, seen from above (x–y) and from the side (x–z) at one scale per view.

use super::Format;
use super::draw as chart;
use super::png_text::PngBackend;
use super::{PlotError, RunOutputs};
use crate::run::trace::col;
use crate::run::{Frame, PackedPose, Playback, ShapeView};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Instants at which the arm is drawn: the first, middle and last playback frames.
const ARM_INSTANTS: usize = 3;

/// The arm's colour (dark grey, paler for earlier instants).
pub(crate) const ARM: RGBColor = RGBColor(60, 60, 60);

/// The obstacles' colour.
pub(crate) fn obstacle_color() -> RGBColor {
    chart::color(3)
}

fn isometry(p: &PackedPose) -> Isometry3<f64> {
    let f = p.map(f64::from);
    Isometry3::from_parts(
        Translation3::new(f[0], f[1], f[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(f[6], f[3], f[4], f[5])),
    )
}

/// Points on `shape` (at `body`'s pose) whose projection's convex hull is the projected
/// outline along any coordinate axis: a ball's (or point's) circles in the three coordinate planes,
/// a capsule's end balls, a cylinder's cap circles, a cuboid's corners, a hull's
/// vertices.
fn outline_points(shape: &ShapeView, body: &Isometry3<f64>) -> Vec<Point3<f64>> {
    let pose = body * isometry(&shape.pose);
    let r = f64::from(shape.radius);
    let h = f64::from(shape.half_height);
    let circle = |c: Point3<f64>, u: Vector3<f64>, v: Vector3<f64>| {
        (0..48).map(move |k| {
            let a = k as f64 * std::f64::consts::TAU / 48.0;
            c + r * (a.cos() * u + a.sin() * v)
        })
    };
    let ball = |c: Point3<f64>| {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        circle(c, x, y)
            .chain(circle(c, y, z))
            .chain(circle(c, z, x))
    };
    match shape.kind.as_str() {
        "ball" | "point" => ball(pose * Point3::origin()).collect(),
        "capsule" => ball(pose * Point3::new(0.0, h, 0.0))
            .chain(ball(pose * Point3::new(0.0, -h, 0.0)))
            .collect(),
        "cylinder" => {
            let (u, v) = (pose * Vector3::x(), pose * Vector3::z());
            circle(pose * Point3::new(0.0, h, 0.0), u, v)
                .chain(circle(pose * Point3::new(0.0, -h, 0.0), u, v))
                .collect()
        }
        "cuboid" => {
            let e = shape.half_extents.map(f64::from);
            (0..8)
                .map(|k| {
                    let s = |b: usize| if k & (1 << b) == 0 { -1.0 } else { 1.0 };
                    pose * Point3::new(s(0) * e[0], s(1) * e[1], s(2) * e[2])
                })
                .collect()
        }
        _ => shape
            .vertices
            .iter()
            .map(|v| pose * Point3::new(v[0].into(), v[1].into(), v[2].into()))
            .collect(),
    }
}

/// The convex hull of `p`, counter-clockwise, closed (first point repeated).
fn hull(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut h: Vec<(f64, f64)> = Vec::new();
    for pass in [p.clone(), p.into_iter().rev().collect()] {
        let start = h.len();
        for q in pass {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h.push(h[0]);
    h
}

/// A view: which world axes go right and up, and their names.
#[derive(Debug, Clone, Copy)]
struct View {
    title: &'static str,
    axes: (usize, usize),
    labels: (&'static str, &'static str),
}

const VIEWS: [View; 2] = [
    View {
        title: "from above (x–y)",
        axes: (0, 1),
        labels: ("x [m]", "y [m]"),
    },
    View {
        title: "from the side (x–z)",
        axes: (0, 2),
        labels: ("x [m]", "z [m]"),
    },
];

/// What Fig. 5 draws, in world coordinates.
struct Scene {
    desired: Vec<Point3<f64>>,
    actual: Vec<Point3<f64>>,
    /// (time, link origins base to tip and the tool point) per instant.
    arms: Vec<(f64, Vec<Point3<f64>>)>,
    /// (name, outline points) per obstacle and instant.
    obstacles: Vec<(String, Vec<Point3<f64>>)>,
}

fn instants(p: &Playback) -> Vec<&Frame> {
    let n = p.frames.len();
    let mut ks: Vec<usize> = (0..ARM_INSTANTS.min(n))
        .map(|i| i * (n - 1) / (ARM_INSTANTS - 1).max(1))
        .collect();
    ks.dedup();
    ks.into_iter().map(|k| &p.frames[k]).collect()
}

fn scene(r: &RunOutputs) -> Result<Scene, PlotError> {
    let pts = |p: &str| -> Result<Vec<Point3<f64>>, PlotError> {
        let (x, y, z) = (
            r.col(&format!("{p}_x"))?,
            r.col(&format!("{p}_y"))?,
            r.col(&format!("{p}_z"))?,
        );
        Ok((0..x.len())
            .map(|k| Point3::new(x[k], y[k], z[k]))
            .collect())
    };
    let mut s = Scene {
        desired: pts(col::DESIRED)?,
        actual: pts(col::ACTUAL)?,
        arms: Vec::new(),
        obstacles: Vec::new(),
    };
    if let Some(p) = &r.playback {
        for f in instants(p) {
            // the link origins, base to tip, then the tool point
            let tool = Point3::from(f.actual.map(f64::from));
            let origins = f.links.iter().map(|l| isometry(l) * Point3::origin());
            s.arms
                .push((f64::from(f.t), origins.chain([tool]).collect()));
            for (o, pose) in p.obstacles.iter().zip(&f.obstacles) {
                let body = isometry(pose);
                let points = o.shapes.iter().flat_map(|sh| outline_points(sh, &body));
                s.obstacles.push((o.name.clone(), points.collect()));
            }
        }
    }
    Ok(s)
}

/// Axis ranges of `view` covering the scene, at one scale on both axes for a plot area
/// `aspect` (width / height) wide.
fn ranges(s: &Scene, v: View, aspect: f64) -> ((f64, f64), (f64, f64)) {
    let all = s
        .desired
        .iter()
        .chain(&s.actual)
        .chain(s.arms.iter().flat_map(|a| &a.1))
        .chain(s.obstacles.iter().flat_map(|o| &o.1));
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in all {
        for (k, a) in [v.axes.0, v.axes.1].into_iter().enumerate() {
            lo[k] = lo[k].min(p[a]);
            hi[k] = hi[k].max(p[a]);
        }
    }
    if !lo[0].is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let mid = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let half_h = (0.5 * (hi[1] - lo[1]))
        .max(0.5 * (hi[0] - lo[0]) / aspect)
        .max(0.01)
        * 1.08;
    let half_w = half_h * aspect;
    (
        (mid[0] - half_w, mid[0] + half_w),
        (mid[1] - half_h, mid[1] + half_h),
    )
}

/// Pixel sizes of each view's chart: label areas and margin, so that the plot area's
/// aspect is known before drawing.
const MARGIN: u32 = 10;
const X_AREA: u32 = 40;
const Y_AREA: u32 = 56;
const PANEL_CAPTION: u32 = 26;

fn draw<'a, DB: DrawingBackend + 'a>(
    root: DrawingArea<DB, Shift>,
    s: &Scene,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root
        .titled(
            "End-effector path, arm and obstacles (Fig. 5)",
            ("sans-serif", 22),
        )
        .map_err(e)?;
    let (w, h) = root.dim_in_pixel();
    let panels = root.split_evenly((1, 2));
    let pw = w / 2 - 2 * MARGIN - Y_AREA;
    let ph = h.saturating_sub(2 * MARGIN + X_AREA + PANEL_CAPTION);
    let aspect = f64::from(pw) / f64::from(ph.max(1));
    for (panel, (i, v)) in panels.iter().zip(VIEWS.iter().enumerate()) {
        let ((x0, x1), (y0, y1)) = ranges(s, *v, aspect);
        let mut ctx = ChartBuilder::on(panel)
            .caption(v.title, ("sans-serif", 16))
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        ctx.configure_mesh()
            .x_desc(v.labels.0)
            .y_desc(v.labels.1)
            .x_labels(6)
            .y_labels(8)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(e)?;
        let xy = |p: &Point3<f64>| (p[v.axes.0], p[v.axes.1]);
        let line = |c: RGBColor, w: u32| {
            move |(px, py): (i32, i32)| {
                PathElement::new(vec![(px, py), (px + 18, py)], c.stroke_width(w))
            }
        };
        let legend = i == 0;
        for (k, (name, points)) in s.obstacles.iter().enumerate() {
            let outline = hull(points.iter().map(xy).collect());
            let c = obstacle_color();
            let a = ctx
                .draw_series(std::iter::once(PathElement::new(
                    outline.clone(),
                    c.stroke_width(1),
                )))
                .map_err(e)?;
            if legend && k == 0 {
                a.label("obstacles").legend(line(c, 2));
            }
            let n = outline.len().saturating_sub(1).max(1) as f64;
            let centre = outline
                .iter()
                .take(outline.len().saturating_sub(1))
                .fold((0.0, 0.0), |m, p| (m.0 + p.0 / n, m.1 + p.1 / n));
            ctx.draw_series([
                Cross::new(centre, 4, c.stroke_width(1)).into_dyn(),
                Text::new(
                    name.clone(),
                    centre,
                    ("sans-serif", 13).into_font().color(&c),
                )
                .into_dyn(),
            ])
            .map_err(e)?;
        }
        let n = s.arms.len();
        for (k, (t, origins)) in s.arms.iter().enumerate() {
            let c = ARM.mix(0.35 + 0.65 * (k + 1) as f64 / n as f64);
            let pts: Vec<(f64, f64)> = origins.iter().map(xy).collect();
            let a = ctx
                .draw_series(std::iter::once(PathElement::new(
                    pts.clone(),
                    c.stroke_width(2),
                )))
                .map_err(e)?;
            if legend {
                a.label(format!("arm at t = {t:.2} s"))
                    .legend(move |(px, py)| {
                        PathElement::new(vec![(px, py), (px + 18, py)], c.stroke_width(2))
                    });
            }
            ctx.draw_series(pts.into_iter().map(|p| Circle::new(p, 2, c.filled())))
                .map_err(e)?;
        }
        let a = ctx
            .draw_series(LineSeries::new(
                s.desired.iter().map(xy),
                chart::color(1).stroke_width(2),
            ))
            .map_err(e)?;
        if legend {
            a.label("desired rd").legend(line(chart::color(1), 2));
        }
        let a = ctx
            .draw_series(LineSeries::new(
                s.actual.iter().map(xy),
                chart::color(0).stroke_width(1),
            ))
            .map_err(e)?;
        if legend {
            a.label("simulated re").legend(line(chart::color(0), 2));
            ctx.configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200))
                .label_font(("sans-serif", 13))
                .position(SeriesLabelPosition::LowerLeft)
                .draw()
                .map_err(e)?;
        }
    }
    root.present().map_err(e)
}

/// Fig. 5: the desired and simulated end-effector paths, with the arm (its link origins
/// joined) and the obstacles at the first, middle and last playback frames when the run
/// wrote playback.json; two views, from above and from the side.
pub fn render_path(r: &RunOutputs, path: &Path, format: Format) -> Result<(), PlotError> {
    chart::register_font();
    let s = scene(r)?;
    let err = |message: String| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    match format {
        Format::Svg => draw(SVGBackend::new(path, chart::SIZE).into_drawing_area(), &s),
        Format::Png => draw(
            PngBackend(BitMapBackend::new(path, chart::SIZE)).into_drawing_area(),
            &s,
        ),
    }
    .map_err(err)
}
