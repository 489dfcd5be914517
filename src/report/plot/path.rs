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

/// The arm's colour at each instant, first to last: three hues apart from each other and
/// from the paths' blue and orange and the obstacles' red (Tableau green, purple, olive).
pub(crate) fn arm_color(instant: usize) -> RGBColor {
    chart::color([2, 4, 8][instant % ARM_INSTANTS])
}

/// Opacity of the arm's filled outline (its edge is drawn opaque).
const ARM_FILL: f64 = 0.22;

/// The obstacles' colour.
pub(crate) fn obstacle_color() -> RGBColor {
    chart::color(3)
}

/// The environment bodies' colour: a grey apart from the arm's hues and the obstacles' red.
pub(crate) fn environment_color() -> RGBColor {
    RGBColor(140, 145, 150)
}

/// Half size of an obstacle's centre cross [px].
const CROSS: u32 = 4;

/// Where an obstacle's label sits from its centre [px]: right of and above the cross, so
/// it never covers it.
const LABEL_OFFSET: (i32, i32) = (7, -17);

/// Width of a label's character, for placing labels apart [px].
const LABEL_CHAR: f64 = 7.0;

/// An obstacle that moves less than this between the drawn instants is drawn once [m].
const STILL: f64 = 1e-4;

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

/// One drawn obstacle position.
struct ObstacleAt {
    /// Its label: the name, and for a moving obstacle the time of this position.
    label: String,
    /// Its centre (the body's origin).
    centre: Point3<f64>,
    /// Outline points of each of its shapes.
    shapes: Vec<Vec<Point3<f64>>>,
    /// An environment body (a table, a floor): drawn grey, and clipped (it does not
    /// widen the view).
    environment: bool,
}

/// What Fig. 5 draws, in world coordinates.
struct Scene {
    desired: Vec<Point3<f64>>,
    actual: Vec<Point3<f64>>,
    /// (time, outline points of each link shape) per instant: the arm's collision
    /// geometry as the playback carries it.
    arms: Vec<(f64, Vec<Vec<Point3<f64>>>)>,
    /// Each obstacle at each instant (once when it does not move).
    obstacles: Vec<ObstacleAt>,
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
        let drawn = instants(p);
        for f in &drawn {
            let shapes = p
                .links
                .iter()
                .zip(&f.links)
                .flat_map(|(l, pose)| {
                    let body = isometry(pose);
                    l.shapes.iter().map(move |sh| outline_points(sh, &body))
                })
                .collect();
            s.arms.push((f64::from(f.t), shapes));
        }
        for (j, o) in p.obstacles.iter().enumerate() {
            let poses: Vec<(f64, Isometry3<f64>)> = drawn
                .iter()
                .filter_map(|f| f.obstacles.get(j).map(|q| (f64::from(f.t), isometry(q))))
                .collect();
            let moves = poses.windows(2).any(|w| {
                (w[1].1.translation.vector - w[0].1.translation.vector).norm() > STILL
                    || w[1].1.rotation.angle_to(&w[0].1.rotation) > STILL
            });
            let shown = if moves {
                &poses[..]
            } else {
                &poses[..poses.len().min(1)]
            };
            for (t, body) in shown {
                s.obstacles.push(ObstacleAt {
                    label: match moves {
                        true => format!("{} at t = {t:.2} s", o.name),
                        false => o.name.clone(),
                    },
                    centre: body * Point3::origin(),
                    shapes: o.shapes.iter().map(|sh| outline_points(sh, body)).collect(),
                    environment: o.environment,
                });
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
        .chain(s.arms.iter().flat_map(|a| a.1.iter().flatten()))
        // environment bodies (a table, a floor) are drawn clipped: they do not widen the view
        .chain(
            s.obstacles
                .iter()
                .filter(|o| !o.environment)
                .flat_map(|o| o.shapes.iter().flatten()),
        );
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

/// What a legend entry's sample is: the very element drawn for it in the views.
#[derive(Debug, Clone, Copy)]
enum Sample {
    /// A link outline: pale fill, opaque edge.
    Outline(RGBColor),
    /// An obstacle or environment body: its outline (a circle here) and its centre
    /// cross, in this colour.
    Obstacle(RGBColor),
    /// A path: a line of this colour and width.
    Line(RGBColor, u32),
}

/// The legend entries of what `s` draws, in drawing order.
fn legend_entries(s: &Scene) -> Vec<(String, Sample)> {
    let mut out: Vec<(String, Sample)> = s
        .arms
        .iter()
        .enumerate()
        .map(|(k, (t, _))| {
            (
                format!("arm at t = {t:.2} s (collision outline)"),
                Sample::Outline(arm_color(k)),
            )
        })
        .collect();
    if s.obstacles.iter().any(|o| !o.environment) {
        out.push((
            "obstacle: outline, centre ×".into(),
            Sample::Obstacle(obstacle_color()),
        ));
    }
    if s.obstacles.iter().any(|o| o.environment) {
        out.push((
            "environment: outline, centre ×".into(),
            Sample::Obstacle(environment_color()),
        ));
    }
    out.push(("desired rd".into(), Sample::Line(chart::color(1), 2)));
    out.push(("simulated re".into(), Sample::Line(chart::color(0), 1)));
    out
}

/// Height of the legend band under the title [px].
const LEGEND_BAND: u32 = 44;

/// The legend, in a band of its own under the title so it covers nothing drawn: entries
/// left to right, wrapped over two lines.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Sample)],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (w, _) = area.dim_in_pixel();
    let (left, right) = (MARGIN as i32 + 8, w as i32 - MARGIN as i32);
    let (mut x, mut y) = (left, 10);
    let grey = RGBColor(60, 60, 60);
    for (text, sample) in entries {
        let width = 26 + (text.chars().count() as f64 * 6.6) as i32 + 18;
        if x + width > right && x > left {
            (x, y) = (left, y + 18);
        }
        match *sample {
            Sample::Outline(c) => {
                let square = vec![(x, y - 5), (x + 18, y - 5), (x + 18, y + 5), (x, y + 5)];
                area.draw(&Polygon::new(square.clone(), c.mix(ARM_FILL).filled()))
                    .map_err(e)?;
                let closed: Vec<(i32, i32)> = square.iter().copied().chain([square[0]]).collect();
                area.draw(&PathElement::new(closed, c.stroke_width(1)))
                    .map_err(e)?;
            }
            Sample::Obstacle(c) => {
                area.draw(&Circle::new((x + 9, y), 7, c.stroke_width(1)))
                    .map_err(e)?;
                area.draw(&Cross::new((x + 9, y), CROSS, c.stroke_width(1)))
                    .map_err(e)?;
            }
            Sample::Line(c, lw) => {
                area.draw(&PathElement::new(
                    vec![(x, y), (x + 18, y)],
                    c.stroke_width(lw),
                ))
                .map_err(e)?;
            }
        }
        area.draw(&Text::new(
            text.clone(),
            (x + 26, y - 7),
            ("sans-serif", 13).into_font().color(&grey),
        ))
        .map_err(e)?;
        x += width;
    }
    Ok(())
}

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
    let (band, root) = root.split_vertically(LEGEND_BAND);
    draw_legend(&band, &legend_entries(s))?;
    let (w, h) = root.dim_in_pixel();
    let panels = root.split_evenly((1, 2));
    let pw = w / 2 - 2 * MARGIN - Y_AREA;
    let ph = h.saturating_sub(2 * MARGIN + X_AREA + PANEL_CAPTION);
    let aspect = f64::from(pw) / f64::from(ph.max(1));
    for (panel, v) in panels.iter().zip(VIEWS.iter()) {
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
        // the arm: each link shape's outline projected (the hull of its projection),
        // filled pale and edged, one colour per instant
        for (k, (_, shapes)) in s.arms.iter().enumerate() {
            let c = arm_color(k);
            let outlines: Vec<Vec<(f64, f64)>> = shapes
                .iter()
                .map(|p| hull(p.iter().map(xy).collect()))
                .filter(|h| h.len() >= 3)
                .collect();
            ctx.draw_series(
                outlines
                    .iter()
                    .map(|h| Polygon::new(h.clone(), c.mix(ARM_FILL).filled())),
            )
            .map_err(e)?;
            ctx.draw_series(
                outlines
                    .into_iter()
                    .map(|h| PathElement::new(h, c.stroke_width(1))),
            )
            .map_err(e)?;
        }
        // obstacles: each shape's outline, a cross at the centre, the label beside it
        let crosses: Vec<(i32, i32)> = s
            .obstacles
            .iter()
            .map(|o| ctx.backend_coord(&xy(&o.centre)))
            .collect();
        // label boxes taken so far [px]: a label goes up a line until it is clear of
        // the others and of every cross
        let mut taken: Vec<[i32; 4]> = crosses
            .iter()
            .map(|&(x, y)| {
                let r = CROSS as i32 + 1;
                [x - r, y - r, x + r, y + r]
            })
            .collect();
        for (k, o) in s.obstacles.iter().enumerate() {
            let c = if o.environment {
                environment_color()
            } else {
                obstacle_color()
            };
            let outlines: Vec<Vec<(f64, f64)>> = o
                .shapes
                .iter()
                .map(|p| hull(p.iter().map(xy).collect()))
                .collect();
            ctx.draw_series(
                outlines
                    .into_iter()
                    .map(|h| PathElement::new(h, c.stroke_width(1))),
            )
            .map_err(e)?;
            let centre = xy(&o.centre);
            ctx.draw_series(std::iter::once(Cross::new(
                centre,
                CROSS,
                c.stroke_width(1),
            )))
            .map_err(e)?;
            let (cx, cy) = crosses[k];
            let width = (o.label.chars().count() as f64 * LABEL_CHAR).ceil() as i32;
            let boxed = |dy: i32| {
                [
                    cx + LABEL_OFFSET.0,
                    cy + dy,
                    cx + LABEL_OFFSET.0 + width,
                    cy + dy + 14,
                ]
            };
            let clear = |b: [i32; 4], taken: &[[i32; 4]]| {
                taken
                    .iter()
                    .all(|t| b[2] <= t[0] || b[0] >= t[2] || b[3] <= t[1] || b[1] >= t[3])
            };
            let mut dy = LABEL_OFFSET.1;
            while !clear(boxed(dy), &taken) && dy > LABEL_OFFSET.1 - 14 * 12 {
                dy -= 14;
            }
            taken.push(boxed(dy));
            ctx.draw_series(std::iter::once(
                EmptyElement::at(centre)
                    + Text::new(
                        o.label.clone(),
                        (LABEL_OFFSET.0, dy),
                        ("sans-serif", 13).into_font().color(&c),
                    ),
            ))
            .map_err(e)?;
        }
        ctx.draw_series(LineSeries::new(
            s.desired.iter().map(xy),
            chart::color(1).stroke_width(2),
        ))
        .map_err(e)?;
        ctx.draw_series(LineSeries::new(
            s.actual.iter().map(xy),
            chart::color(0).stroke_width(1),
        ))
        .map_err(e)?;
    }
    root.present().map_err(e)
}

/// Fig. 5: the desired and simulated end-effector paths, with the arm (the projected
/// outline of each link's collision shapes, one colour per instant) and the obstacles
/// (outline and centre; a moving one at each instant, labelled with its time) at the
/// first, middle and last playback frames when the run wrote playback.json; two views,
/// from above and from the side.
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
