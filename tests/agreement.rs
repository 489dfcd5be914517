//! `clearance agree` and `stress::agree`: the bundled worlds' verdicts on Rapier and the
//! twin, a sweep's seeds, the files written, and refused options.

use clearance::World;
use clearance::physics::EngineKind;
use clearance::stress::{Cases, agree};
use std::process::Command;

fn world(name: &str, sets: &[&str]) -> World {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::load_with(
        format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR")),
        &sets,
    )
    .unwrap()
}

#[test]
fn the_bundled_moving_worlds_get_one_verdict_on_rapier_and_the_twin() {
    let ws = [
        world("crossing", &[]),
        world("crossing", &["controller.scheme=none"]),
        world("paper_circle", &[]),
    ];
    let cases: Vec<Cases> = ws.iter().map(Cases::World).collect();
    let a = agree(&cases, &[EngineKind::Rapier, EngineKind::Kinematic], 2).unwrap();
    assert_eq!((a.agreeing, a.cases_run), (3, 3));
    assert!(a.ci95.0 > 0.2 && a.ci95.1 == 1.0, "{:?}", a.ci95);
    // Without avoidance both engines see the forearm hit, first; the figures are each
    // engine's own (Rapier's arm is pushed, the twin's passes through).
    let hit = &a.cases[1];
    assert!(hit.runs.iter().all(|r| !r.collision_free));
    assert!(
        hit.runs
            .iter()
            .all(|r| r.first_contact.as_ref().unwrap().0 == "E2_link")
    );
    assert!(hit.runs[0].max_tracking_error > hit.runs[1].max_tracking_error);
    let md = a.markdown();
    assert!(md.contains("3 of 3 cases agree"), "{md}");
    assert!(md.contains("Disagreements: 0"), "{md}");
    assert_eq!(md.matches("| crossing |").count(), 4, "{md}");
}

#[test]
fn a_sweeps_seeds_are_the_stress_scenarios_on_each_engine() {
    let w = world("stress_fast", &["sim.duration=1.0"]);
    let seeds = vec![5000, 5001, 5002];
    let a = agree(
        &[Cases::Seeds(&w, seeds.clone())],
        &[EngineKind::Rapier, EngineKind::Kinematic],
        2,
    )
    .unwrap();
    assert_eq!(a.cases_run, 3);
    let got: Vec<Option<u64>> = a.cases.iter().map(|c| c.seed).collect();
    assert_eq!(got, seeds.into_iter().map(Some).collect::<Vec<_>>());
    for c in &a.cases {
        assert_eq!(c.world, format!("stress_fast_seed{}", c.seed.unwrap()));
        // Each engine ran the seed's scenario to its end (1 s at 5 ms).
        assert!(
            c.runs
                .iter()
                .all(|r| r.engine == EngineKind::Rapier || r.engine == EngineKind::Kinematic)
        );
        assert_eq!(c.runs.len(), 2);
    }
    // The library refuses what the command line refuses.
    let one = agree(&[Cases::World(&w)], &[EngineKind::Rapier], 1).unwrap_err();
    assert!(one.to_string().contains("at least two"), "{one}");
    if !EngineKind::Mujoco.available() {
        let e = agree(
            &[Cases::World(&w)],
            &[EngineKind::Rapier, EngineKind::Mujoco],
            1,
        )
        .unwrap_err();
        assert!(e.to_string().contains("no MuJoCo engine"), "{e}");
    }
    // The world without [stress] cannot give seeds.
    let e = agree(
        &[Cases::Seeds(&world("crossing", &[]), vec![1])],
        &[EngineKind::Rapier, EngineKind::Kinematic],
        1,
    )
    .unwrap_err();
    assert!(e.to_string().contains("no [stress] table"), "{e}");
}

fn cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn clearance_agree_writes_its_files_and_refuses_bad_options() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let o = cli(&[
        "agree",
        "worlds/crossing.toml",
        "worlds/orbit.toml",
        "--engines",
        "rapier,kinematic",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("agreement.md")).unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains(&md));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("agreement.json")).unwrap())
            .unwrap();
    assert_eq!(json["cases_run"], 2);
    assert_eq!(json["engines"], serde_json::json!(["rapier", "kinematic"]));
    for (args, expected) in [
        (
            &["agree", "worlds/crossing.toml", "--engines", "rapier"][..],
            "at least two engines",
        ),
        (
            &[
                "agree",
                "worlds/crossing.toml",
                "--runs",
                "3",
                "--engines",
                "rapier,kinematic",
            ][..],
            "no [stress] table",
        ),
        (
            &[
                "agree",
                "worlds/crossing.toml",
                "--engines",
                "rapier,bullet",
            ][..],
            "bullet",
        ),
    ] {
        let o = cli(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
    if !EngineKind::Mujoco.available() {
        let o = cli(&[
            "agree",
            "worlds/crossing.toml",
            "--engines",
            "rapier,mujoco",
        ]);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("no MuJoCo engine"));
    }
}
