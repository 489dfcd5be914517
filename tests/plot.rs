//! Figures and scheme comparisons: produced for the paper world and a stress scenario,
//! SVG output stable against a snapshot and read back (margin line, series length, axis
//! ranges), bad outputs named, the comparison table and the README's Fig. 9 share
//! recomputed from the runs' traces.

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
            .map(|(t, v)| (*t, *v))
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

fn world(name: &str) -> World {
    World::load(format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap()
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
    assert!(fig7.contains("time [s]") && fig7.contains("clearance [m]"));
    assert!(fig7.contains("safety margin"));
    for o in obstacles {
        assert!(
            fig7.contains(&format!("clearance to {o}")),
            "legend lacks {o}"
        );
    }
    assert!(svg("fig6_tracking_error").contains("tracking error [mm]"));
    assert!(svg("fig8_joint_rates").contains("joint rate [rad/s]"));
    assert!(svg("fig9_objective").contains("rad²/s²"));
    assert!(svg("iterations").contains("iterations [-]"));
}

#[test]
fn the_paper_world_gets_all_figures() {
    let dir = tempfile::tempdir().unwrap();
    let w = world("paper_circle");
    run_to_dir(&w, dir.path()).unwrap();
    assert_figures(dir.path(), &["O1".into(), "O2".into()]);
    assert_eq!(w.controller.params.safety_margin, 0.05);
    assert_fig7_reads_right(dir.path(), w.controller.params.safety_margin);
}

#[test]
fn a_stress_scenario_gets_all_figures() {
    let base = world("stress_moving");
    let spec = base.stress.clone().unwrap();
    let sc = clearance::stress::scenario(&base, &spec, spec.seed + 4).unwrap();
    let dir = tempfile::tempdir().unwrap();
    run_to_dir(&sc.world, dir.path()).unwrap();
    let names: Vec<String> = sc.world.obstacles.iter().map(|o| o.name.clone()).collect();
    assert!(!names.is_empty());
    assert_figures(dir.path(), &names);
}

/// A small fixed run output, so the snapshot depends on the plotting code only.
fn fixed_outputs(dir: &Path) {
    let mut csv = String::from(
        "time,q0,qdot0,qdot_cmd0,rd_x,rd_y,rd_z,re_x,re_y,re_z,tracking_error,clearance_A,objective,iterations,status,safe_action,critical_points\n",
    );
    for k in 1..=40 {
        let t = k as f64 * 0.05;
        let e = 1e-4 * (1.0 + (3.0 * t).sin());
        csv += &format!(
            "{t:.6},{:.6},{:.6},{:.6},{:.6},{:.6},1.0,{:.6},{:.6},1.0,{e:.9e},{:.6},{:.6},{},solved,none,{}\n",
            0.1 * t,
            0.1,
            0.1,
            0.2 * t.cos(),
            0.2 * t.sin(),
            0.2 * t.cos() + e,
            0.2 * t.sin(),
            0.02 + 0.05 * t,
            0.005 * t,
            1 + k % 3,
            usize::from(t < 0.6)
        );
    }
    std::fs::write(dir.join("trace.csv"), csv).unwrap();
    std::fs::write(dir.join("summary.json"), r#"{"safety_margin": 0.05}"#).unwrap();
}

#[test]
fn svg_output_matches_its_snapshot() {
    let dir = tempfile::tempdir().unwrap();
    fixed_outputs(dir.path());
    plot::plot_run(dir.path(), Format::Svg).unwrap();
    let snapshots = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    for name in ["fig6_tracking_error", "fig7_clearance"] {
        let got = std::fs::read_to_string(dir.path().join(format!("{name}.svg"))).unwrap();
        let path = snapshots.join(format!("{name}.svg"));
        if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
            std::fs::write(&path, &got).unwrap();
        }
        let want = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (UPDATE_SNAPSHOTS=1 writes it)", path.display()));
        assert!(got == want, "{name}.svg differs from {}", path.display());
    }
    // what the snapshot shows: margin 0.05 (summary.json), 40 rows over 0.05..2.0 s
    assert_fig7_reads_right(dir.path(), 0.05);
    let fig = svg::parse(&std::fs::read_to_string(dir.path().join("fig7_clearance.svg")).unwrap());
    let line = &fig.lines_in(palette(0), "1")[0].points;
    assert_eq!(line.len(), 40);
    // clearance_A = 0.02 + 0.05 t: 0.0225 at t = 0.05 s, 0.12 at t = 2 s
    let (dx, dy) = fig.per_pixel();
    let (a, b) = (line[0], line[39]);
    assert!((fig.x(a.0) - 0.05).abs() <= 1.5 * dx && (fig.y(a.1) - 0.0225).abs() <= 1.5 * dy);
    assert!((fig.x(b.0) - 2.0).abs() <= 1.5 * dx && (fig.y(b.1) - 0.12).abs() <= 1.5 * dy);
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
    let c = clearance::report::compare::compare(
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
