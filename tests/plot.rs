//! Figures and scheme comparisons: produced for the paper world and a stress scenario,
//! SVG output stable against a snapshot, bad outputs named, the comparison table.

use clearance::report::plot::{self, Format, RunOutputs};
use clearance::run::Trace;
use clearance::run::run_to_dir;
use clearance::world::World;
use std::path::Path;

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
    run_to_dir(&world("paper_circle"), dir.path()).unwrap();
    assert_figures(dir.path(), &["O1".into(), "O2".into()]);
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
    let cost = c.cost.first().expect("inequality and sign both ran");
    assert!((0.0..=1.0).contains(&cost.all));
    assert!(md.contains("at or below that of `sign`"));
    for f in ["fig7_clearance.svg", "fig9_objective.svg"] {
        let svg = std::fs::read_to_string(dir.path().join(f)).unwrap();
        for s in ["inequality", "damper", "sign", "equality", "none"] {
            assert!(svg.contains(s), "{f} lacks a line for {s}");
        }
    }
}
