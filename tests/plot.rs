//! Figures and scheme comparisons: produced for the paper world and a stress scenario,
//! SVG output stable against a snapshot and read back (margin line, series length, axis
//! ranges), bad outputs named, the comparison table and the README's Fig. 9 share
//! recomputed from the runs' traces.

mod common;

use common::world;

mod svg;

use clearance::control::FAR;
use clearance::report::plot::{self, Format, RunOutputs};
use clearance::run::Trace;
use clearance::run::run_to_dir;
use clearance::world::World;
use std::path::Path;

/// trace.csv read with nothing but `split(',')`: (header, rows of cells).
fn csv(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// One column of a trace read by [`csv`].
fn column(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<String> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[i].clone()).collect()
}

fn numbers(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    column(header, rows, name)
        .iter()
        .map(|v| v.parse().unwrap_or_else(|_| panic!("{name}: '{v}'")))
        .collect()
}

/// What a reader checks on a one-run Fig. 7: the dashed margin line sits at `margin`
/// across the whole time axis, and each obstacle's line has one point per trace row
/// nearer than FAR, from the first time to the last, inside the axis ranges.
fn assert_fig7_reads_right(dir: &Path, margin: f64) {
    let fig = svg::parse(&std::fs::read_to_string(dir.join("fig7_clearance.svg")).unwrap());
    // Fig. 7 is in mm, as Fig. 6 and the console
    let margin = 1e3 * margin;
    let (header, rows) = csv(dir);
    let time = numbers(&header, &rows, "time");
    let ((x0, x1), (y0, y1)) = fig.plot_area();
    let (dx, dy) = fig.per_pixel();
    let hl = fig.dashed_hlines();
    assert_eq!(hl.len(), 1, "one dashed line (the margin): {hl:?}");
    let (py, from, to) = hl[0];
    assert!(
        (fig.y(py) - margin).abs() <= 1.5 * dy,
        "the margin line is drawn at {} (pixel {py}), not at {margin}",
        fig.y(py)
    );
    assert!(
        from - x0 <= 12.0 && x1 - to <= 12.0,
        "the margin line spans pixels {from}..{to}, the axis {x0}..{x1}"
    );
    let obstacles: Vec<&String> = header
        .iter()
        .filter(|h| h.starts_with("clearance_"))
        .collect();
    assert!(!obstacles.is_empty());
    let (ymin, ymax) = (fig.y(y1), fig.y(y0));
    for (k, name) in obstacles.iter().enumerate() {
        let d = numbers(&header, &rows, name);
        let near: Vec<(f64, f64)> = time
            .iter()
            .zip(&d)
            .filter(|(_, v)| **v < FAR * 0.99)
            .map(|(t, v)| (*t, 1e3 * *v))
            .collect();
        let stroke = palette(k);
        let lines = fig.lines_in(stroke, "1");
        assert_eq!(lines.len(), 1, "{name}: one line in {stroke}");
        let pts = &lines[0].points;
        assert_eq!(
            pts.len(),
            near.len(),
            "{name}: {} points drawn for {} trace rows",
            pts.len(),
            near.len()
        );
        let (first, last) = (pts[0], pts[pts.len() - 1]);
        assert!(
            (fig.x(first.0) - near[0].0).abs() <= 1.5 * dx
                && (fig.x(last.0) - near[near.len() - 1].0).abs() <= 1.5 * dx,
            "{name}: drawn from t = {} to {}, the trace from {} to {}",
            fig.x(first.0),
            fig.x(last.0),
            near[0].0,
            near[near.len() - 1].0
        );
        for (p, (t, v)) in pts.iter().zip(&near) {
            assert!(
                (fig.x(p.0) - t).abs() <= 1.5 * dx && (fig.y(p.1) - v).abs() <= 1.5 * dy,
                "{name}: ({t}, {v}) drawn at ({}, {})",
                fig.x(p.0),
                fig.y(p.1)
            );
        }
        let lo = near.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = near.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        assert!(
            ymin <= lo && hi <= ymax,
            "{name}: values {lo}..{hi} outside the y axis {ymin}..{ymax}"
        );
    }
    // the numbered ticks lie on the axes and bracket the data to within one tick step
    let all: Vec<f64> = obstacles
        .iter()
        .flat_map(|n| numbers(&header, &rows, n))
        .filter(|v| *v < FAR * 0.99)
        .map(|v| 1e3 * v)
        .chain([margin])
        .collect();
    let (lo, hi) = (
        all.iter().copied().fold(f64::INFINITY, f64::min),
        all.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let ticks: Vec<f64> = fig.y_ticks.iter().map(|t| t.0).collect();
    let step = ticks[1] - ticks[0];
    let (tmin, tmax) = (ticks[0], ticks[ticks.len() - 1]);
    assert!(
        tmin <= lo + step.abs() && tmax >= hi - step.abs() && tmin >= ymin && tmax <= ymax,
        "y ticks {ticks:?} do not bracket the values {lo}..{hi}"
    );
    let xt: Vec<f64> = fig.x_ticks.iter().map(|t| t.0).collect();
    let (t0, t1) = (time[0], time[time.len() - 1]);
    assert!(
        fig.x(x0) <= t0 + dx && fig.x(x1) >= t1 - dx,
        "the time axis {}..{} does not span the run {t0}..{t1}",
        fig.x(x0),
        fig.x(x1)
    );
    let xstep = xt[1] - xt[0];
    assert!(
        xt[0] <= t0 + xstep && xt[xt.len() - 1] >= t1 - xstep,
        "x ticks {xt:?} do not bracket {t0}..{t1}"
    );
}

/// The chart palette (Tableau 10) as plotters writes it, first colours.
fn palette(k: usize) -> &'static str {
    ["#1F77B4", "#FF7F0E", "#2CA02C", "#D62728", "#9467BD"][k]
}

fn assert_figures(dir: &Path, obstacles: &[String]) {
    for format in [Format::Svg, Format::Png] {
        let files = plot::plot_run(dir, format).unwrap();
        assert_eq!(files.len(), 6);
        for f in &files {
            let bytes = std::fs::read(f).unwrap();
            assert!(
                bytes.len() > 5_000,
                "{} is only {} bytes",
                f.display(),
                bytes.len()
            );
            if format == Format::Png {
                assert_eq!(&bytes[1..4], b"PNG", "{}", f.display());
            }
        }
    }
    let svg = |name: &str| std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
    let fig7 = svg("fig7_clearance");
    assert!(fig7.contains("time [s]") && fig7.contains("clearance [mm]"));
    assert!(fig7.contains("safety margin"));
    for o in obstacles {
        assert!(
            fig7.contains(&format!("clearance to {o}")),
            "legend lacks {o}"
        );
    }
    assert!(svg("fig6_tracking_error").contains("tracking error [mm]"));
    assert!(svg("fig8_joint_rates").contains("joint rate θ̇ [rad/s]"));
    assert!(svg("fig9_objective").contains("rad²/s²"));
    assert!(svg("iterations").contains("iterations [-]"));
}

#[test]
fn the_paper_world_gets_all_figures() {
    let dir = tempfile::tempdir().unwrap();
    let w = world("paper_circle", &[]);
    run_to_dir(&w, dir.path()).unwrap();
    assert_figures(dir.path(), &["O1".into(), "O2".into()]);
    assert_eq!(w.controller.params.safety_margin, 0.05);
    assert_fig7_reads_right(dir.path(), w.controller.params.safety_margin);
    // Fig. 5: each obstacle's outline and name where the world puts it, in both views
    let f5 = svg::parse(&std::fs::read_to_string(dir.path().join("fig5_path.svg")).unwrap());
    for (view, axes) in &fig5_views(&f5) {
        let (dx, dy) = view.per_pixel();
        let outlines = obstacle_outlines(view);
        for o in &w.obstacles {
            let at = (o.position[axes.0], o.position[axes.1]);
            assert!(
                outlines
                    .iter()
                    .any(|(c, _)| (c.0 - at.0).abs() <= 2.0 * dx && (c.1 - at.1).abs() <= 2.0 * dy),
                "{} at {at:?} not among the outlines {outlines:?}",
                o.name
            );
            assert!(view.has_text(&o.name), "{} unnamed", o.name);
        }
    }
    // Fig. 8 names the joints as the URDF does
    let f8 = svg::parse(&std::fs::read_to_string(dir.path().join("fig8_joint_rates.svg")).unwrap());
    for j in w.robot.movable_joints() {
        assert!(f8.has_text(&j.name), "Fig. 8 lacks joint {}", j.name);
    }
}

#[test]
fn a_stress_scenario_gets_all_figures() {
    let base = world("stress_moving", &[]);
    let spec = base.stress.clone().unwrap();
    let sc = clearance::stress::scenario(&base, &spec, spec.seed + 4).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run_to_dir(&sc.world, dir.path()).unwrap();
    let names: Vec<String> = sc.world.obstacles.iter().map(|o| o.name.clone()).collect();
    assert!(!names.is_empty());
    assert_figures(dir.path(), &names);
}

/// The fixture's rows: t = 0 (the start) and 40 steps of 0.05 s.
const ROWS: usize = 41;
const DT: f64 = 0.05;

/// The fixture's columns at row k: (time, qdot, qdot_cmd, tracking error, clearance_A,
/// objective, iterations); row 0 is the start (no command: cmd, objective, iterations 0).
fn fixture_row(k: usize) -> (f64, f64, f64, f64, f64, f64, usize) {
    let t = k as f64 * DT;
    let qdot = 0.1 + 0.05 * (2.0 * t).sin();
    let step = k > 0;
    (
        t,
        qdot,
        if step { qdot + 0.02 } else { 0.0 },
        1e-4 * (1.0 + (3.0 * t).sin()),
        0.02 + 0.05 * t,
        if step { 0.005 * t } else { 0.0 },
        if step { 1 + k % 3 } else { 0 },
    )
}

/// The fixture's obstacle A: a ball of radius 0.03 m at (0.15, −0.1, 0.4).
const OBSTACLE: [f64; 3] = [0.15, -0.1, 0.4];
const OBSTACLE_RADIUS: f64 = 0.03;

/// The fixture's obstacle B (a ball of the same radius) at playback frame time t: it moves
/// along x.
fn moving_obstacle(t: f64) -> [f64; 3] {
    [-0.2 + 0.1 * t, 0.1, 0.5]
}

/// The fixture's link balls' radius.
const LINK_RADIUS: f64 = 0.02;

/// The fixture's link origins at playback frame time t (base, upper, fore) and tool.
fn fixture_arm(t: f64) -> [[f64; 3]; 4] {
    [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.3],
        [0.1 * t, 0.05, 0.6],
        [0.2 * t.cos(), 0.2 * t.sin(), 1.0],
    ]
}

const FRAMES: [f64; 3] = [0.05, 1.0, 2.0];

/// A small fixed run output, so the snapshots depend on the plotting code only: one
/// joint J1, one obstacle A, the t = 0 row and 40 steps, three playback frames.
fn fixed_outputs(dir: &Path) {
    let mut csv = String::from(
        "time,q[J1],qdot[J1],qdot_cmd[J1],rd_x,rd_y,rd_z,re_x,re_y,re_z,tracking_error,clearance_A,objective,iterations,status,safe_action,critical_points\n",
    );
    for k in 0..ROWS {
        let (t, qdot, cmd, e, d, obj, it) = fixture_row(k);
        let status = if k == 0 { "start" } else { "solved" };
        csv += &format!(
            "{t:.6},{:.6},{qdot:.6},{cmd:.6},{:.6},{:.6},1.0,{:.6},{:.6},1.0,{e:.9e},{d:.6},{obj:.6},{it},{status},none,{}\n",
            0.1 * t,
            0.2 * t.cos(),
            0.2 * t.sin(),
            0.2 * t.cos() + e,
            0.2 * t.sin(),
            usize::from(k > 0 && t < 0.6)
        );
    }
    std::fs::write(dir.join("trace.csv"), csv).unwrap();
    std::fs::write(
        dir.join("summary.json"),
        r#"{"world": "fixture", "scheme": "inequality", "solver": "sdnn", "safety_margin": 0.05}"#,
    )
    .unwrap();
    let ball = |r: f64| {
        serde_json::json!({"kind": "ball", "radius": r, "half_height": 0.0,
            "half_extents": [0.0, 0.0, 0.0], "pose": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]})
    };
    let pose = |p: [f64; 3]| serde_json::json!([p[0], p[1], p[2], 0.0, 0.0, 0.0, 1.0]);
    let frames: Vec<serde_json::Value> = FRAMES
        .iter()
        .map(|&t| {
            let a = fixture_arm(t);
            serde_json::json!({"t": t, "links": [pose(a[0]), pose(a[1]), pose(a[2])],
                "obstacles": [pose(OBSTACLE), pose(moving_obstacle(t))], "desired": a[3], "actual": a[3],
                "critical": [], "contacts": [], "tracking_error": 0.0, "clearance": 0.1})
        })
        .collect();
    let playback = serde_json::json!({
        "world": "fixture", "controller": "inequality, sdnn", "safety_margin": 0.05,
        "links": [{"name": "base", "shapes": [ball(LINK_RADIUS)]}, {"name": "upper", "shapes": [ball(LINK_RADIUS)]},
                  {"name": "fore", "shapes": [ball(LINK_RADIUS)]}],
        "obstacles": [{"name": "A", "shapes": [ball(OBSTACLE_RADIUS)]},
                      {"name": "B", "shapes": [ball(OBSTACLE_RADIUS)]}],
        "frames": frames,
    });
    std::fs::write(dir.join("playback.json"), playback.to_string()).unwrap();
}

/// `line` shows `want` point by point (to 1.5 pixels), so it has the series' length and
/// range.
fn assert_line_shows(fig: &svg::Figure, line: &svg::Line, want: &[(f64, f64)], what: &str) {
    let (dx, dy) = fig.per_pixel();
    assert_eq!(
        line.points.len(),
        want.len(),
        "{what}: points drawn vs rows"
    );
    for (p, (x, y)) in line.points.iter().zip(want) {
        assert!(
            (fig.x(p.0) - x).abs() <= 1.5 * dx && (fig.y(p.1) - y).abs() <= 1.5 * dy,
            "{what}: ({x}, {y}) drawn at ({}, {})",
            fig.x(p.0),
            fig.y(p.1)
        );
    }
}

/// The mean of a closed outline's points (without the repeated first point).
fn centroid(points: &[(f64, f64)]) -> (f64, f64) {
    let p = &points[..points.len() - 1];
    let n = p.len() as f64;
    (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    )
}

/// Fig. 5's two views (pixel x below and above the middle of the 900 px figure), with
/// the world axes each shows.
fn fig5_views(fig: &svg::Figure) -> [(svg::Figure, (usize, usize)); 2] {
    [
        (fig.panel(0.0, 450.0), (0, 1)),
        (fig.panel(450.0, 900.0), (0, 2)),
    ]
}

/// Obstacle outlines (plotters' red, width 1, closed) in `view`, as data centroids and
/// largest data radii.
fn obstacle_outlines(view: &svg::Figure) -> Vec<((f64, f64), f64)> {
    view.lines_in(palette(3), "1")
        .into_iter()
        .filter(|l| l.points.len() > 8 && l.points[0] == l.points[l.points.len() - 1])
        .map(|l| {
            let c = centroid(&l.points);
            let data: Vec<(f64, f64)> = l
                .points
                .iter()
                .map(|p| (view.x(p.0), view.y(p.1)))
                .collect();
            let cd = (view.x(c.0), view.y(c.1));
            let r = data
                .iter()
                .map(|p| ((p.0 - cd.0).powi(2) + (p.1 - cd.1).powi(2)).sqrt())
                .fold(0.0, f64::max);
            (cd, r)
        })
        .collect()
}

#[test]
fn every_figure_matches_its_snapshot_and_reads_right() {
    let dir = tempfile::tempdir().unwrap();
    fixed_outputs(dir.path());
    plot::plot_run(dir.path(), Format::Svg).unwrap();
    let snapshots = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let names = [
        "fig5_path",
        "fig6_tracking_error",
        "fig7_clearance",
        "fig8_joint_rates",
        "fig9_objective",
        "iterations",
    ];
    for name in names {
        let got = std::fs::read_to_string(dir.path().join(format!("{name}.svg"))).unwrap();
        let path = snapshots.join(format!("{name}.svg"));
        if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
            std::fs::write(&path, &got).unwrap();
        }
        let want = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (UPDATE_SNAPSHOTS=1 writes it)", path.display()));
        assert!(got == want, "{name}.svg differs from {}", path.display());
    }
    let fig = |name: &str| {
        svg::parse(&std::fs::read_to_string(dir.path().join(format!("{name}.svg"))).unwrap())
    };
    let rows: Vec<_> = (0..ROWS).map(fixture_row).collect();
    let steps = &rows[1..];

    // Fig. 7: margin 0.05 (summary.json), 41 rows over 0..2.0 s
    assert_fig7_reads_right(dir.path(), 0.05);
    let f7 = fig("fig7_clearance");
    let want: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, 1e3 * r.4)).collect();
    assert_line_shows(&f7, f7.lines_in(palette(0), "1")[0], &want, "clearance_A");
    assert!(
        f7.has_text("Clearance to each obstacle, scheme inequality (Fig. 7)"),
        "Fig. 7 names the scheme: {:?}",
        f7.texts
    );
    assert!(f7.has_text("clearance to A") && f7.has_text("safety margin"));

    // Fig. 6: the tracking error in mm from t = 0, the legend naming quantity and run
    let f6 = fig("fig6_tracking_error");
    let lines = f6.lines_in(palette(0), "1");
    assert_eq!(lines.len(), 1);
    let want: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, 1e3 * r.3)).collect();
    assert_line_shows(&f6, lines[0], &want, "tracking error");
    assert!(
        f6.has_text("|rd − re|: fixture, inequality, sdnn"),
        "{:?}",
        f6.texts
    );
    assert!(!f6.has_text("run"));

    // Fig. 9 and iterations: the steps' commands only, from t = dt (no t = 0 point)
    let f9 = fig("fig9_objective");
    let want: Vec<(f64, f64)> = steps.iter().map(|r| (r.0, r.5)).collect();
    assert_line_shows(&f9, f9.lines_in(palette(0), "1")[0], &want, "objective");
    assert!(
        f9.has_text("½‖θ̇‖²: fixture, inequality, sdnn"),
        "{:?}",
        f9.texts
    );
    assert!(f9.has_text("½‖θ̇‖² [rad²/s²]"));
    let fi = fig("iterations");
    let want: Vec<(f64, f64)> = steps.iter().map(|r| (r.0, r.6 as f64)).collect();
    assert_line_shows(&fi, fi.lines_in(palette(0), "1")[0], &want, "iterations");
    // a count: whole-number ticks, written without decimals
    assert!(fi.y_ticks.len() >= 2, "{:?}", fi.y_ticks);
    for label in &fi.y_tick_labels {
        assert!(
            label.parse::<u64>().is_ok(),
            "iteration tick '{label}' is not a whole number: {:?}",
            fi.y_tick_labels
        );
    }
    assert!(fi.has_text("iterations: fixture, inequality, sdnn"));

    // Fig. 8: J1 measured (pale, solid, from t = 0) and commanded (dashed, from t = dt)
    let f8 = fig("fig8_joint_rates");
    let (dx, dy) = f8.per_pixel();
    let j1 = f8.lines_in(palette(0), "1");
    let solid: Vec<&&svg::Line> = j1.iter().filter(|l| l.opacity < 1.0).collect();
    assert_eq!(solid.len(), 1, "one pale (measured) line for J1");
    assert!(
        (solid[0].opacity - 0.5).abs() < 1e-6,
        "measured is half transparent"
    );
    let want: Vec<(f64, f64)> = rows.iter().map(|r| (r.0, r.1)).collect();
    assert_line_shows(&f8, solid[0], &want, "qdot[J1]");
    let dashes: Vec<&&svg::Line> = j1.iter().filter(|l| l.points.len() == 2).collect();
    assert!(
        dashes.len() >= 20,
        "commanded J1 is dashed: {} dashes",
        dashes.len()
    );
    assert!(dashes.iter().all(|d| d.opacity == 1.0));
    let (cmd_lo, cmd_hi) = steps
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |m, r| {
            (m.0.min(r.2), m.1.max(r.2))
        });
    let ends: Vec<(f64, f64)> = dashes
        .iter()
        .flat_map(|d| d.points.iter().map(|p| (f8.x(p.0), f8.y(p.1))))
        .collect();
    for (t, v) in &ends {
        assert!(
            *t >= DT - 1.5 * dx,
            "a commanded dash at t = {t}, before the first step"
        );
        assert!(
            (cmd_lo - 1.5 * dy..=cmd_hi + 1.5 * dy).contains(v),
            "a commanded dash at {v}, the command spans {cmd_lo}..{cmd_hi}"
        );
    }
    let first = ends.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
    let last = ends.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (first - DT).abs() <= 1.5 * dx && (last - 2.0).abs() <= 0.03,
        "dashes {first}..{last}"
    );
    for t in ["J1", "measured", "commanded", "joint rate θ̇ [rad/s]"] {
        assert!(f8.has_text(t), "Fig. 8 lacks '{t}': {:?}", f8.texts);
    }

    // Fig. 5: both views name their axes, show A where it is, B at each instant with its
    // time, the arm by its links' collision outlines, and a legend of what is drawn
    let f5 = fig("fig5_path");
    assert_fig5_reads_right(&f5);
}

/// The `svg` colour "#RRGGBB" as numbers.
fn rgb_of(c: &str) -> (f64, f64, f64) {
    let v = |i: usize| f64::from(u8::from_str_radix(&c[i..i + 2], 16).unwrap());
    (v(1), v(3), v(5))
}

/// Fig. 5 of the fixture, read as a reader reads it.
fn assert_fig5_reads_right(f5: &svg::Figure) {
    // the legend band under the title: each entry's sample is the element left of its text
    let legend_text = |t: &str| {
        f5.texts
            .iter()
            .find(|x| x.0 == t)
            .map(|x| (x.1, x.2))
            .unwrap_or_else(|| panic!("no legend entry '{t}': {:?}", f5.texts))
    };
    let beside = |(x, y): (f64, f64)| {
        move |p: (f64, f64)| (x - 30.0..x).contains(&p.0) && (y - 4.0..y + 20.0).contains(&p.1)
    };
    let mut arm_colours = Vec::new();
    for t in FRAMES {
        let at = legend_text(&format!("arm at t = {t:.2} s (collision outline)"));
        let sample: Vec<&svg::Polygon> = f5
            .polygons
            .iter()
            .filter(|p| p.points.iter().all(|q| beside(at)(*q)))
            .collect();
        assert_eq!(sample.len(), 1, "the arm's legend sample at t = {t}");
        arm_colours.push(sample[0].fill.clone());
    }
    // three colours a reader tells apart (not three greys)
    for i in 0..arm_colours.len() {
        for j in 0..i {
            let (a, b) = (rgb_of(&arm_colours[i]), rgb_of(&arm_colours[j]));
            let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2) + (a.2 - b.2).powi(2)).sqrt();
            assert!(d > 100.0, "arm colours {arm_colours:?} look alike");
        }
        let (r, g, b) = rgb_of(&arm_colours[i]);
        assert!(
            r.max(g).max(b) - r.min(g).min(b) > 60.0,
            "{} is a grey",
            arm_colours[i]
        );
    }
    let red = palette(3);
    let at = legend_text("obstacle: outline, centre ×");
    let sample: Vec<&svg::Mark> = f5
        .marks
        .iter()
        .filter(|m| beside(at)(m.from) && beside(at)(m.to))
        .collect();
    assert!(
        sample.iter().all(|m| m.stroke == red)
            && sample.iter().filter(|m| m.r == 0.0).count() == 2
            && sample.iter().filter(|m| m.r > 0.0).count() == 1,
        "the obstacle's sample is a red outline and a red cross: {sample:?}"
    );
    for t in ["desired rd", "simulated re"] {
        let at = legend_text(t);
        assert!(
            f5.lines
                .iter()
                .any(|l| l.points.iter().all(|q| beside(at)(*q))),
            "no sample line for '{t}'"
        );
    }
    // no other entry: every legend text is one of these
    let legend_band: Vec<&String> = f5
        .texts
        .iter()
        .filter(|t| t.2 > 25.0 && t.2 < 70.0)
        .map(|t| &t.0)
        .collect();
    assert_eq!(legend_band.len(), FRAMES.len() + 3, "{legend_band:?}");

    for ((view, axes), labels) in fig5_views(f5)
        .iter()
        .zip([["x [m]", "y [m]"], ["x [m]", "z [m]"]])
    {
        let (dx, dy) = view.per_pixel();
        let px = dx.max(dy);
        let near = |c: (f64, f64), p: [f64; 3]| {
            (c.0 - p[axes.0]).abs() <= 2.0 * dx && (c.1 - p[axes.1]).abs() <= 2.0 * dy
        };
        for l in labels {
            assert!(view.has_text(l), "a view lacks '{l}': {:?}", view.texts);
        }
        // obstacles: A (still) once, B (moving) at each instant; each a red outline
        let outlines = obstacle_outlines(view);
        assert_eq!(outlines.len(), 1 + FRAMES.len(), "{outlines:?}");
        assert_eq!(
            outlines.iter().filter(|(c, _)| near(*c, OBSTACLE)).count(),
            1,
            "A drawn once: {outlines:?}"
        );
        for t in FRAMES {
            assert!(
                outlines.iter().any(|(c, _)| near(*c, moving_obstacle(t))),
                "B at t = {t} not drawn: {outlines:?}"
            );
        }
        for (_, r) in &outlines {
            assert!((r - OBSTACLE_RADIUS).abs() <= 2.0 * px, "a radius {r}");
        }
        // each drawn position is labelled (B with its time) beside its cross, not on it
        let crosses: Vec<(f64, f64)> = view
            .marks
            .iter()
            .filter(|m| m.stroke == red && m.r == 0.0 && m.from.1 > 70.0)
            .map(|m| (0.5 * (m.from.0 + m.to.0), 0.5 * (m.from.1 + m.to.1)))
            .collect();
        let labelled = [("A".to_string(), OBSTACLE)].into_iter().chain(
            FRAMES
                .iter()
                .map(|&t| (format!("B at t = {t:.2} s"), moving_obstacle(t))),
        );
        for (label, p) in labelled {
            let text = view
                .texts
                .iter()
                .find(|t| t.0 == label)
                .unwrap_or_else(|| panic!("no label '{label}': {:?}", view.texts));
            let cross = crosses
                .iter()
                .find(|c| near((view.x(c.0), view.y(c.1)), p))
                .unwrap_or_else(|| panic!("no cross at {label}: {crosses:?}"));
            let (w, h) = (label.chars().count() as f64 * 6.0, 12.0);
            let clear = text.1 >= cross.0 + 5.0
                || text.1 + w <= cross.0 - 5.0
                || text.2 >= cross.1 + 5.0
                || text.2 + h <= cross.1 - 5.0;
            assert!(
                clear,
                "'{label}' at ({}, {}) covers its cross {cross:?}",
                text.1, text.2
            );
            assert!(
                (text.1 - cross.0).abs() < 40.0 && (text.2 - cross.1).abs() < 80.0,
                "'{label}' far from its cross"
            );
        }
        // the arm: at each instant, each link's collision outline (a ball of LINK_RADIUS
        // at the link origin) in that instant's colour, filled pale and edged
        for (t, colour) in FRAMES.iter().zip(&arm_colours) {
            let edges: Vec<((f64, f64), f64)> = view
                .lines_in(colour, "1")
                .into_iter()
                .filter(|l| l.points.len() > 8 && l.points[0] == l.points[l.points.len() - 1])
                .map(|l| {
                    let c = centroid(&l.points);
                    let cd = (view.x(c.0), view.y(c.1));
                    let r = l
                        .points
                        .iter()
                        .map(|p| {
                            ((view.x(p.0) - cd.0).powi(2) + (view.y(p.1) - cd.1).powi(2)).sqrt()
                        })
                        .fold(0.0, f64::max);
                    (cd, r)
                })
                .collect();
            let origins = &fixture_arm(*t)[..3];
            assert_eq!(edges.len(), origins.len(), "the arm at t = {t}: {edges:?}");
            for o in origins {
                assert!(
                    edges
                        .iter()
                        .any(|(c, r)| near(*c, *o) && (r - LINK_RADIUS).abs() <= 2.0 * px),
                    "no link outline at {o:?} at t = {t}: {edges:?}"
                );
            }
            let fills = view
                .polygons
                .iter()
                .filter(|p| &p.fill == colour && p.opacity < 0.5 && p.points.len() > 8)
                .count();
            assert_eq!(fills, origins.len(), "filled outlines at t = {t}");
        }
        // no stick figure: no polyline joins the link origins
        assert!(
            !view
                .lines
                .iter()
                .any(|l| l.points.len() == 4 && l.width == "2"),
            "a stick figure is drawn"
        );
    }
}

/// Dark pixels (x, y) of a PNG's rows 0..rows.
fn dark_pixels(path: &Path, rows: u32) -> Vec<(u32, u32)> {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let mut out = Vec::new();
    for y in 0..rows.min(info.height) {
        for x in 0..info.width {
            let i = (y * info.width + x) as usize * channels;
            let sum: u32 = buf[i..i + 3].iter().map(|&v| u32::from(v)).sum();
            if sum < 3 * 128 {
                out.push((x, y));
            }
        }
    }
    out
}

#[test]
fn a_png_draws_the_dot_of_theta_dot_above_the_theta() {
    let dir = tempfile::tempdir().unwrap();
    let chart = |title: &str| plot::Chart {
        title: title.into(),
        x_label: "time [s]".into(),
        y_label: "y".into(),
        ..plot::Chart::default()
    };
    let (plain, dotted) = (
        dir.path().join("theta.png"),
        dir.path().join("theta_dot.png"),
    );
    plot::render(&chart("θ"), &plain, Format::Png).unwrap();
    plot::render(&chart("θ̇"), &dotted, Format::Png).unwrap();
    // the title band: the top 40 rows
    let theta = dark_pixels(&plain, 40);
    assert!(theta.len() > 20, "θ is drawn: {} dark pixels", theta.len());
    let (x0, x1) = (
        theta.iter().map(|p| p.0).min().unwrap(),
        theta.iter().map(|p| p.0).max().unwrap(),
    );
    let top = theta.iter().map(|p| p.1).min().unwrap();
    let dot: Vec<(u32, u32)> = dark_pixels(&dotted, 40)
        .into_iter()
        .filter(|p| !theta.contains(p))
        .collect();
    assert!(
        dot.len() >= 3,
        "θ̇ draws a dot: {} more dark pixels than θ",
        dot.len()
    );
    for (x, y) in &dot {
        assert!(
            *y < top,
            "a dot pixel at row {y}, not above θ's top row {top}"
        );
        assert!(
            (x0..=x1).contains(x),
            "a dot pixel at column {x}, θ spans {x0}..{x1}"
        );
    }
}

#[test]
fn a_bad_trace_names_file_and_line() {
    let e = Trace::parse("time,a\n0.1,2\n0.2,x\n", Path::new("run/trace.csv")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "run/trace.csv:3: column 'a' holds 'x'; expected a number"
    );
    let e = Trace::parse("time,a\n0.1\n", Path::new("t.csv")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.csv:2: 1 cells; expected 2 as in the header"
    );
    let dir = tempfile::tempdir().unwrap();
    let e = RunOutputs::read(dir.path()).unwrap_err().to_string();
    assert!(e.contains("trace.csv: cannot read"), "{e}");
}

#[test]
fn compare_on_the_paper_world_gives_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let schemes = clearance::scheme::Scheme::ALL;
    let path = format!("{}/worlds/paper_circle.toml", env!("CARGO_MANIFEST_DIR"));
    let c = clearance::report::compare::compare_schemes(
        Path::new(&path),
        &[],
        &schemes,
        &[],
        None,
        dir.path(),
        Format::Svg,
    )
    .unwrap();
    let md = std::fs::read_to_string(dir.path().join("comparison.md")).unwrap();
    assert_eq!(
        md.lines().filter(|l| l.starts_with("| ")).count(),
        1 + schemes.len(),
        "{md}"
    );
    assert!(md.contains("| inequality | rapier | yes |"), "{md}");
    assert!(md.contains("| none | rapier | **no** |"), "{md}");
    // Fig. 9's share, recomputed from the inequality and sign traces
    assert_eq!(c.cost.len(), 1, "one engine: {:?}", c.cost);
    let cost = c.cost[0];
    let (all, before, t_fallback) =
        independent_share(&dir.path().join("inequality"), &dir.path().join("sign"));
    assert!(
        (cost.all - all).abs() < 1e-12,
        "compare reports {} over all steps, the traces give {all}",
        cost.all
    );
    let (b, t) = cost.before_fallback.expect("a run falls back");
    assert!(
        (b - before).abs() < 1e-12 && (t - t_fallback).abs() < 1e-9,
        "compare reports {b} before t = {t}, the traces give {before} before t = {t_fallback}"
    );
    // the README's figures (Fig. 9 paragraph): 36.4 % of all steps (after the fallback
    // eq. 6's arm tracks at its best effort), 25.3 % before the fallback at t = 7.335 s
    assert!(
        (100.0 * all - 36.4).abs() < 0.1,
        "share over all steps {:.2} %",
        100.0 * all
    );
    assert!(
        (100.0 * before - 25.3).abs() < 0.1,
        "share before the fallback {:.2} %",
        100.0 * before
    );
    assert!(
        (t_fallback - 7.335).abs() < 1e-9,
        "first fallback at {t_fallback} s"
    );
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let sentence = format!(
        "at {:.1} % of all steps and at {:.1} % of the steps before the first fallback to a safe action (t = {t_fallback:.3} s)",
        100.0 * all,
        100.0 * before
    );
    assert!(
        md.contains(&sentence),
        "comparison.md lacks '{sentence}':\n{md}"
    );
    assert!(readme.contains(&sentence), "README.md lacks '{sentence}'");
    for f in ["fig7_clearance.svg", "fig9_objective.svg"] {
        let svg = std::fs::read_to_string(dir.path().join(f)).unwrap();
        for s in ["inequality", "damper", "sign", "equality", "none"] {
            assert!(svg.contains(s), "{f} lacks a line for {s}");
        }
    }
}

/// Fig. 9's share from two runs' trace.csv, written out independently of
/// `report::compare`: the share of steps k with obj_ineq[k] ≤ obj_sign[k]·(1 + 1e-3) +
/// 1e-9, over all steps and over the steps before either run's first safe action other
/// than "none"; and the time of that first fallback.
fn independent_share(ineq: &Path, sign: &Path) -> (f64, f64, f64) {
    let (hi, ri) = csv(ineq);
    let (hs, rs) = csv(sign);
    let (oi, os) = (
        numbers(&hi, &ri, "objective"),
        numbers(&hs, &rs, "objective"),
    );
    let (ai, as_) = (
        column(&hi, &ri, "safe_action"),
        column(&hs, &rs, "safe_action"),
    );
    let time = numbers(&hi, &ri, "time");
    // row 0 is the start (t = 0, no solve): the steps are the rows after it
    for (h, r) in [(&hi, &ri), (&hs, &rs)] {
        assert_eq!(column(h, r, "status")[0], "start");
    }
    let (oi, os, ai, as_, time) = (&oi[1..], &os[1..], &ai[1..], &as_[1..], &time[1..]);
    assert_eq!(oi.len(), 2000, "the paper run has 2000 steps");
    assert_eq!(os.len(), 2000);
    let mut below = 0usize;
    let mut below_before = 0usize;
    let mut fallback: Option<usize> = None;
    for k in 0..oi.len() {
        if fallback.is_none() && (ai[k] != "none" || as_[k] != "none") {
            fallback = Some(k);
        }
        let at_or_below = oi[k] <= os[k] * (1.0 + 1e-3) + 1e-9;
        if at_or_below {
            below += 1;
            if fallback.is_none() {
                below_before += 1;
            }
        }
    }
    let k = fallback.expect("the sign run falls back (README: from 7.3 s)");
    assert!(k > 0);
    (
        below as f64 / oi.len() as f64,
        below_before as f64 / k as f64,
        time[k],
    )
}

/// The timeline strip's row rectangles in one SVG: the three rows' pixel y (from their
/// pale backgrounds), then each row's coloured rectangles (x, width, fill).
fn strip_rows(fig: &svg::Figure) -> Vec<Vec<(f64, f64, String)>> {
    let mut ys: Vec<f64> = fig
        .rects
        .iter()
        .filter(|r| r.fill == "#F6F6F6" && r.y >= 560.0)
        .map(|r| r.y)
        .collect();
    ys.sort_by(f64::total_cmp);
    ys.iter()
        .map(|&y| {
            fig.rects
                .iter()
                .filter(|r| r.y == y && r.fill != "#F6F6F6")
                .map(|r| {
                    assert!(r.height >= 10.0, "a row rectangle {} px tall", r.height);
                    (r.x, r.width, r.fill.clone())
                })
                .collect()
        })
        .collect()
}

/// Fig. 7 of the run in `dir` shows its timeline strip: each row's rectangles are the
/// trace's steps in their colours (every step's middle inside a rectangle of its colour,
/// each colour's total width its steps' time to a pixel per rectangle), and `marks`
/// (time, stroke) are lines in the strip.
fn assert_strip_reads_right(dir: &Path, marks: &[(f64, &str)]) {
    use clearance::report::timeline::{CONTACT_COLOR, action_color, status_color};
    let fig = svg::parse(&std::fs::read_to_string(dir.join("fig7_clearance.svg")).unwrap());
    for name in ["QP", "safe action", "contact"] {
        assert!(fig.has_text(name), "the strip's row {name} is not named");
    }
    let (header, rows) = csv(dir);
    let time = numbers(&header, &rows, "time");
    let status = column(&header, &rows, "status");
    let action = column(&header, &rows, "safe_action");
    let contacts = column(&header, &rows, "contacts");
    let want: [Vec<Option<&str>>; 3] = [
        status.iter().map(|s| status_color(s)).collect(),
        action
            .iter()
            .map(|a| (a != "none").then(|| action_color(a).unwrap()))
            .collect(),
        contacts
            .iter()
            .map(|c| (!c.is_empty()).then_some(CONTACT_COLOR))
            .collect(),
    ];
    let drawn = strip_rows(&fig);
    assert_eq!(drawn.len(), 3, "three rows");
    let dx = fig.per_pixel().0;
    let px = |t: f64| {
        // the pixel of time t, through the chart's x ticks
        let (x0, x1) = (fig.x_ticks[0], fig.x_ticks[fig.x_ticks.len() - 1]);
        x0.1 + (t - x0.0) / (x1.0 - x0.0) * (x1.1 - x0.1)
    };
    for (row, (want, drawn)) in ["QP", "safe action", "contact"]
        .iter()
        .zip(want.iter().zip(&drawn))
    {
        let mut steps = std::collections::BTreeMap::<&str, (f64, usize)>::new();
        for k in 1..time.len() {
            let Some(c) = want[k] else { continue };
            let e = steps.entry(c).or_default();
            e.0 += time[k] - time[k - 1];
            let mid = px(0.5 * (time[k - 1] + time[k]));
            assert!(
                drawn
                    .iter()
                    .any(|(x, w, f)| f == c && *x - 1.0 <= mid && mid <= x + w + 1.0),
                "{row}: the step at {} s ({c}) is not drawn at pixel {mid}",
                time[k]
            );
        }
        for (x, _, f) in drawn {
            let e = steps
                .get_mut(f.as_str())
                .unwrap_or_else(|| panic!("{row}: a rectangle in {f} at {x}, no step of it"));
            e.1 += 1;
        }
        for (c, (t, n)) in &steps {
            let width: f64 = drawn.iter().filter(|r| r.2 == *c).map(|r| r.1).sum();
            assert!(
                (width * dx - t).abs() <= (*n as f64 + 1.0) * dx,
                "{row}: {c} drawn over {} s, its steps last {t} s",
                width * dx
            );
        }
    }
    // marks: lines from above the rows into them
    let rows_top = fig
        .rects
        .iter()
        .filter(|r| r.fill == "#F6F6F6")
        .map(|r| r.y)
        .fold(f64::INFINITY, f64::min);
    let lines: Vec<&svg::Line> = fig
        .lines
        .iter()
        .filter(|l| {
            l.width == "1"
                && l.points.len() == 2
                && l.points[0].0 == l.points[1].0
                && l.points[0].1 < rows_top
                && l.points[1].1 > rows_top
        })
        .collect();
    for (t, stroke) in marks {
        assert!(
            lines
                .iter()
                .any(|l| l.stroke == *stroke && (fig.x(l.points[0].0) - t).abs() <= 1.5 * dx),
            "no mark in {stroke} at {t} s"
        );
    }
    assert!(lines.len() >= marks.len());
}

/// Fig. 7's plot area shades the run's steps in contact (trace.csv's `contacts`, the
/// physics' verdict): every touching step's middle is inside a shaded band, every band
/// starts and ends where a stretch of touching steps does, and the legend names it;
/// a run without contact has neither.
fn assert_fig7_shades_contacts(dir: &Path) {
    use clearance::report::timeline::CONTACT_COLOR;
    let fig = svg::parse(&std::fs::read_to_string(dir.join("fig7_clearance.svg")).unwrap());
    let (header, rows) = csv(dir);
    let time = numbers(&header, &rows, "time");
    let contacts = column(&header, &rows, "contacts");
    let (dx, _) = fig.per_pixel();
    // the chart's bands (the plot area's height), not the strip's contact row under it
    // nor the legend's swatch
    let ((_, _), (y0, y1)) = fig.plot_area();
    let bands: Vec<(f64, f64)> = fig
        .rects
        .iter()
        .filter(|r| r.fill.eq_ignore_ascii_case(CONTACT_COLOR) && r.y + r.height < 560.0)
        .filter(|r| r.height >= 0.9 * (y1 - y0))
        .map(|r| (fig.x(r.x), fig.x(r.x + r.width)))
        .collect();
    let mut stretches: Vec<(f64, f64)> = Vec::new();
    for k in 1..time.len() {
        if contacts[k].is_empty() {
            continue;
        }
        match stretches.last_mut() {
            Some(s) if s.1 == time[k - 1] => s.1 = time[k],
            _ => stretches.push((time[k - 1], time[k])),
        }
    }
    assert_eq!(
        bands.len(),
        stretches.len(),
        "shaded bands {bands:?} vs contact stretches {stretches:?}"
    );
    for ((a, b), (s0, s1)) in bands.iter().zip(&stretches) {
        assert!(
            (a - s0).abs() <= 1.5 * dx && (b - s1).abs() <= 1.5 * dx.max(s1 - s0),
            "band {a}..{b} for the contact stretch {s0}..{s1}"
        );
    }
    assert_eq!(fig.has_text("contact (physics)"), !stretches.is_empty());
}

#[test]
fn fig7_draws_the_runs_timeline_strip() {
    use clearance::report::timeline::{CONTACT_COLOR, MARGIN_COLOR};
    use clearance::run::{EventLog, What};
    let kinematic = |name: &str, sets: &[&str]| {
        let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        sets.push("sim.engine=kinematic".into());
        World::load_with(
            format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR")),
            &sets,
        )
        .unwrap()
    };
    // two_cubes goes infeasible and tracks at best effort; crossing without avoidance
    // touches
    for (name, sets) in [
        ("two_cubes", &[][..]),
        ("crossing", &["controller.scheme=none"][..]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        run_to_dir(&kinematic(name, sets), dir.path()).unwrap();
        plot::plot_run(dir.path(), Format::Svg).unwrap();
        let events =
            EventLog::parse(&std::fs::read_to_string(dir.path().join("events.jsonl")).unwrap())
                .unwrap();
        let marks: Vec<(f64, &str)> = events
            .iter()
            .filter_map(|e| match e.what {
                What::MarginEnter { .. } => Some((e.time, MARGIN_COLOR)),
                What::ContactBegin { .. } => Some((e.time, CONTACT_COLOR)),
                _ => None,
            })
            .collect();
        assert!(!marks.is_empty(), "{name}: {events:?}");
        assert_strip_reads_right(dir.path(), &marks);
        let (header, rows) = csv(dir.path());
        match name {
            "two_cubes" => assert!(column(&header, &rows, "status").contains(&"infeasible".into())),
            _ => assert!(marks.iter().any(|m| m.1 == CONTACT_COLOR)),
        }
        assert_fig7_reads_right(dir.path(), 0.05);
        assert_fig7_shades_contacts(dir.path());

        // without events.jsonl (an older run folder): the marks from the trace, where an
        // obstacle's clearance falls below the margin and where one is newly touched
        std::fs::remove_file(dir.path().join("events.jsonl")).unwrap();
        plot::plot_run(dir.path(), Format::Svg).unwrap();
        let time = numbers(&header, &rows, "time");
        let mut from_trace = Vec::new();
        for h in header.iter().filter(|h| h.starts_with("clearance_")) {
            let d = numbers(&header, &rows, h);
            for k in 0..d.len() {
                if d[k] < 0.05 && (k == 0 || d[k - 1] >= 0.05) {
                    from_trace.push((time[k], MARGIN_COLOR));
                }
            }
        }
        let contacts = column(&header, &rows, "contacts");
        for k in 1..contacts.len() {
            if !contacts[k].is_empty() && contacts[k - 1].is_empty() {
                from_trace.push((time[k], CONTACT_COLOR));
            }
        }
        assert!(!from_trace.is_empty());
        assert_strip_reads_right(dir.path(), &from_trace);

        // a bad line is named
        std::fs::write(
            dir.path().join("events.jsonl"),
            "{\"time\": 0.5, \"kind\": \"diverged\"}\n{\"time\": 1.0}\n",
        )
        .unwrap();
        let e = plot::plot_run(dir.path(), Format::Svg)
            .unwrap_err()
            .to_string();
        assert!(e.contains("events.jsonl:2: not an event"), "{e}");
    }
}
