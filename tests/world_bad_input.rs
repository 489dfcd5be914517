//! Bad world input, one regression per class: a located error with exit status 2, or a
//! correct result; never a panic, a hang, a silent default or a NaN reported as a result.
//! Plus the divergence verdict, torn files, line-by-line recovery of runs.jsonl, and a
//! property test that mutates a bundled world.

// World errors are large by design (they carry the file text for snippets).
#![allow(clippy::result_large_err)]

mod common;

use clearance::physics::Truth;
use clearance::physics::{Engine, EngineKind, KinematicEngine, SceneShapes};
use clearance::run::{AtomicFile, Runner};
use clearance::stress::{self, RunRecord, ScenarioParams};
use clearance::world::World;
use common::clearance;
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::io::Write;
use std::path::{Path, PathBuf};

fn base_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml")).unwrap()
}

/// Writes `text` as a world beside the bundled ones (so its URDF path resolves).
fn world_file(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("w.toml");
    let text = text.replace(
        "\"../urdf/pa10.urdf\"",
        &format!("\"{}/urdf/pa10.urdf\"", env!("CARGO_MANIFEST_DIR")),
    );
    std::fs::write(&p, text).unwrap();
    p
}

/// `clearance check` on `text` edited by `edit`: exit 2 and stderr containing `wanted`.
fn refused(edit: impl Fn(String) -> String, wanted: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let text = edit(base_text());
    let p = world_file(dir.path(), &text);
    let o = clearance(&["check", p.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "accepted:\n{text}\nstderr: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    // The message itself, unwrapped: file:line:column, then what was expected.
    let err = World::load(&p).unwrap_err().to_string();
    for w in wanted {
        assert!(err.contains(w), "missing {w:?} in:\n{err}");
    }
    assert!(err.contains("w.toml:"), "no file:line in {err}");
}

#[test]
fn absurd_numbers_are_refused_where_they_stand() {
    let with_sim =
        |extra: &'static str| move |t: String| t.replace("[sim]\n", &format!("[sim]\n{extra}\n"));
    refused(
        with_sim("gravity = [0.0, 0.0, -1e5]"),
        &["beyond any planet's"],
    );
    refused(
        with_sim("gravity = [0.0, 0.0, nan]"),
        &["gravity must be three finite numbers"],
    );
    refused(
        |t| t.replace("dt = 0.005", "dt = 0.0001\nduration = 1e6"),
        &["steps; expected 1 to 1000000"],
    );
    refused(with_sim("duration = 1e-5"), &["0 steps; expected 1 to"]);
    refused(
        |t| t.replace("radius = 0.04", "radius = inf"),
        &["radius must be a finite number > 0"],
    );
    refused(|t| t.replace("radius = 0.04", "radius = 1e300"), &["≤ 1e6"]);
}

/// The obstacle rules have one home: a world built in code is refused with the world
/// file's words for the same bad number.
#[test]
fn an_obstacle_built_in_code_meets_the_world_files_rules() {
    use clearance::physics::{Body, Obstacle, ObstacleShape};
    use clearance::{Point3, Vector3};
    let add = |shape: ObstacleShape, body: Body| {
        let w = common::world("crossing", &[]);
        w.with_obstacle(Obstacle {
            name: "extra".into(),
            shape,
            position: Point3::new(2.0, 2.0, 2.0),
            body,
            orientation: clearance::UnitQuaternion::identity(),
        })
        .map(|_| ())
        .map_err(|e| e.message)
    };
    let ball = ObstacleShape::Ball { radius: 0.05 };
    let e = add(
        ObstacleShape::Ball {
            radius: f64::INFINITY,
        },
        Body::Fixed,
    )
    .unwrap_err();
    assert!(e.contains("radius must be a finite number > 0"), "{e}");
    refused(
        |t| t.replace("radius = 0.04", "radius = inf"),
        &["radius must be a finite number > 0"],
    );
    let cube = ObstacleShape::Cuboid {
        half_extents: Vector3::new(0.1, -0.1, 0.1),
    };
    let e = add(cube, Body::Fixed).unwrap_err();
    assert!(e.contains("half_extents must all be > 0"), "{e}");
    refused(
        |t| {
            t.replace(
                "{ type = \"ball\", radius = 0.04 }",
                "{ type = \"cuboid\", half_extents = [0.1, -0.1, 0.1] }",
            )
        },
        &["half_extents must all be > 0"],
    );
    let thrown = Body::Dynamic {
        mass: 1.0,
        velocity: Vector3::new(0.0, f64::NAN, 0.0),
    };
    let e = add(ball.clone(), thrown).unwrap_err();
    assert!(e.contains("velocity must be three finite numbers"), "{e}");
    refused(
        |t| {
            t.replace(
                "body = \"kinematic\"",
                "body = \"dynamic\"\nmass = 1.0\nvelocity = [0.0, nan, 0.0]",
            )
            .replace("motion = ", "# motion = ")
        },
        &["velocity must be three finite numbers"],
    );
    assert_eq!(add(ball, Body::Fixed), Ok(()));
}

#[test]
fn fixed_length_arrays_take_exactly_their_length() {
    refused(
        |t| t.replace("position = [", "position = [9.0, "),
        &["invalid length 4, expected exactly 3 numbers"],
    );
    refused(
        |t| t.replace("position = [", "position = [\"x\", "),
        &["invalid type: string \"x\""],
    );
}

#[test]
fn expectations_must_be_numbers_that_can_be_met() {
    refused(
        |t| t.replace("max_tracking_error = 1e-3", "max_tracking_error = nan"),
        &["expect.max_tracking_error must be a finite number ≥ 0"],
    );
    refused(
        |t| t + "min_clearance = -inf\n",
        &["expect.min_clearance must be a finite number"],
    );
}

#[test]
fn names_cannot_escape_the_output_folder_or_break_the_trace() {
    refused(
        |t| t.replacen("name = \"crossing\"", "name = \"../../etc\"", 1),
        &["names the output folder"],
    );
    refused(
        |t| t.replace("name = \"crosser\"", "name = \"a,b\""),
        &["becomes a trace.csv column"],
    );
    refused(
        |t| t.replace("name = \"crosser\"", "name = \"a\\nb\""),
        &["becomes a trace.csv column"],
    );
    // a second obstacle of the same name, refused at its name (line 32 of the edited file)
    refused(
        |t| {
            t.replace("\n[expect]", "\n[[obstacle]]\nname = \"crosser\"\nshape = { type = \"point\" }\nposition = [2.0, 2.0, 2.0]\nbody = \"fixed\"\n\n[expect]")
        },
        &["obstacle name 'crosser' is used twice", "w.toml:32:"],
    );
}

#[test]
fn set_errors_name_the_argument_and_its_key() {
    let o = clearance(&["check", "worlds/crossing.toml", "--set", "sim.dt=-3"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--set 'sim.dt=-3': sim.dt: dt must be a finite number > 0"),
        "{err}"
    );
    let o = clearance(&[
        "check",
        "worlds/crossing.toml",
        "--set",
        "obstacle.0.position=[1, 2]",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--set 'obstacle.0.position=[1, 2]': obstacle.0.position: invalid length 2"),
        "{err}"
    );
}

/// The kinematic twin, until step `at`, after which its joint positions turn NaN.
struct Diverging {
    inner: KinematicEngine,
    steps: usize,
    at: usize,
}

impl Engine for Diverging {
    fn kind(&self) -> EngineKind {
        EngineKind::Kinematic
    }
    fn shapes(&self) -> &SceneShapes {
        self.inner.shapes()
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn measure(&self, range: f64) -> Truth {
        let mut m = self.inner.measure(range);
        if self.steps >= self.at {
            m.exact.joint_positions[2] = f64::NAN;
        }
        m
    }
    fn set_joint_rate_targets(&mut self, rates: &[f64]) {
        self.inner.set_joint_rate_targets(rates);
    }
    fn advance(&mut self) {
        self.inner.advance();
        self.steps += 1;
    }
    fn steer_obstacle(
        &mut self,
        index: usize,
        position: nalgebra::Point3<f64>,
        velocity: nalgebra::Vector3<f64>,
    ) -> Result<(), clearance::physics::SteerError> {
        self.inner.steer_obstacle(index, position, velocity)
    }
}

#[test]
fn a_non_finite_state_is_a_divergence_never_collision_free() {
    let w = World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml")).unwrap();
    let inner = KinematicEngine::new(&w.robot, &w.initial_joints, &w.obstacles, &w.sim);
    let engine = Box::new(Diverging {
        inner,
        steps: 0,
        at: 50,
    });
    let mut runner = Runner::with_engine(&w, engine);
    let mut steps = 0;
    while !runner.finished() {
        runner.step();
        steps += 1;
    }
    assert_eq!(
        steps, 50,
        "the run stops at the first non-finite measurement"
    );
    let s = runner.finish();
    assert_eq!(s.status, clearance::run::RunStatus::Diverged);
    let d = s.divergence.clone().unwrap();
    assert_eq!(d.what, "joint position 2");
    assert!((d.time - 0.25).abs() < 1e-9, "{}", d.time);
    assert!(!s.collision_free && !s.passed());
    assert!(s.expectations.iter().any(|e| e.name == "finite" && !e.pass));
    let json = serde_json::to_string(&s).unwrap();
    // Every number of the summary is finite (serde_json would write NaN as null).
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let nulls: Vec<&str> = v
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, x)| {
            x.is_null() && !matches!(k.as_str(), "first_contact" | "first_self_contact")
        })
        .map(|(k, _)| k.as_str())
        .collect();
    assert!(nulls.is_empty(), "{nulls:?} in {json}");
    for v in [
        s.max_tracking_error,
        s.rms_tracking_error,
        s.min_clearance.overall,
        s.mean_objective,
    ] {
        assert!(v.is_finite(), "{json}");
    }
    // A stress record of it counts as a collision and says it diverged.
    let params = ScenarioParams {
        obstacles: 1,
        max_speed: 0.1,
        max_radius: 0.04,
        motions: vec!["crossing".into()],
    };
    let r = RunRecord::finished(7, params, &s, 0.0);
    assert!(r.diverged && !r.collision_free);
    let sum = stress::summarize(&[r]);
    assert_eq!(sum.diverged, vec![7]);
    assert_eq!(sum.overall.collisions, 1);
}

#[test]
fn an_unwritten_file_leaves_nothing_behind_and_a_run_leaves_no_partial_files() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("summary.json");
    std::fs::write(&target, "old").unwrap();
    {
        let mut f = AtomicFile::create(&target).unwrap();
        f.write_all(b"half a summ").unwrap();
        // dropped without commit: a killed or failed write
    }
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
    let w = World::load_with(
        concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml"),
        &["sim.duration=0.1".into()],
    )
    .unwrap();
    clearance::run::run_to_dir(&w, dir.path()).unwrap();
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
    for f in ["trace.csv", "summary.json", "playback.json"] {
        assert!(names.iter().any(|n| n == f), "{names:?}");
    }
}

#[test]
fn a_bad_line_in_runs_jsonl_loses_only_itself_and_is_named() {
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/stress_moving.toml"
    ))
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.jsonl");
    stress::sweep(
        &[1000, 1001],
        1,
        &out,
        &|s| stress::run_seed(&w, s),
        &|_, _, _| {},
    )
    .unwrap();
    let mut bytes = std::fs::read(&out).unwrap();
    let first_end = bytes.iter().position(|b| *b == b'\n').unwrap() + 1;
    let mut corrupt = bytes.split_off(first_end);
    bytes.extend_from_slice(b"{\"seed\": 5, \xff\xfe}\n");
    bytes.append(&mut corrupt);
    std::fs::write(&out, &bytes).unwrap();
    let (records, notes) = stress::read_records_noting(&out).unwrap();
    assert_eq!(
        records.iter().map(|r| r.seed).collect::<Vec<_>>(),
        vec![1000, 1001]
    );
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("runs.jsonl:2: skipped: not UTF-8"),
        "{notes:?}"
    );
    // The CLI resumes and reports from it, warning with the place.
    let o = clearance(&["stress-report", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("runs.jsonl:2: skipped"));
}

/// One edit of a world's text: `kind` picks the edit, `at` and `with` where and what.
fn mutate(text: &str, kind: usize, at: Index, with: usize) -> String {
    let b = text.as_bytes();
    let mut numbers = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if (b[i].is_ascii_digit() || b[i] == b'-') && (i == 0 || !b[i - 1].is_ascii_alphanumeric())
        {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b"-.e+".contains(&b[i])) {
                i += 1;
            }
            numbers.push((s, i));
        }
        i += 1;
    }
    let lines: Vec<&str> = text.lines().collect();
    match kind {
        0 | 1 => {
            let (s, e) = numbers[at.index(numbers.len())];
            let values = [
                "nan", "inf", "-inf", "1e308", "-1e308", "0", "-1", "1e-300", "7",
            ];
            format!(
                "{}{}{}",
                &text[..s],
                values[with % values.len()],
                &text[e..]
            )
        }
        2 => {
            let k = at.index(lines.len());
            let kept: Vec<&str> = lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect();
            kept.join("\n")
        }
        3 => {
            let mut out: Vec<&str> = lines.clone();
            out.insert(at.index(lines.len()), lines[with % lines.len()]);
            out.join("\n")
        }
        _ => text[..text.floor_char_boundary(at.index(text.len()))].to_string(),
    }
}

#[test]
fn mutated_worlds_load_clean_or_fail_with_a_located_message() {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml"));
    let text = base_text();
    let config = Config {
        cases: 160,
        failure_persistence: None,
        ..Config::default()
    };
    // a fixed seed: the same cases on every run and machine
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let counts = std::cell::Cell::new((0, 0));
    let outcome = runner.run(
        &(0..5usize, any::<Index>(), 0..16usize),
        |(kind, at, with)| {
            let mutated = mutate(&text, kind, at, with);
            let result = std::panic::catch_unwind(|| World::from_str_with(&mutated, &path, &[]));
            let Ok(result) = result else {
                return Err(TestCaseError::fail(format!(
                    "the loader panicked on:\n{mutated}"
                )));
            };
            let (a, r) = counts.get();
            match result {
                Err(e) => {
                    counts.set((a, r + 1));
                    prop_assert!(e.to_string().contains("crossing.toml"), "{e}");
                }
                Ok(mut w) => {
                    counts.set((a + 1, r));
                    // A short run on the kinematic twin: finite figures, or a divergence.
                    w.sim.engine = EngineKind::Kinematic;
                    w.sim.duration = w.sim.duration.min(0.2);
                    let s = clearance::run::run(&w, None).unwrap();
                    if s.divergence.is_none() {
                        for v in [
                            s.max_tracking_error,
                            s.rms_tracking_error,
                            s.min_clearance.overall,
                        ] {
                            prop_assert!(v.is_finite(), "{mutated}\n{s:?}");
                        }
                    } else {
                        prop_assert!(!s.collision_free && !s.passed());
                    }
                }
            }
            Ok(())
        },
    );
    if let Err(e) = outcome {
        panic!("{e}");
    }
    let (accepted, refused) = counts.get();
    assert!(
        accepted > 10 && refused > 10,
        "accepted {accepted}, refused {refused}"
    );
}

#[test]
fn a_sweep_has_a_bounded_number_of_runs() {
    for runs in ["0", "99999999999"] {
        let dir = tempfile::tempdir().unwrap();
        let o = clearance(&[
            "stress",
            "worlds/stress_moving.toml",
            "--runs",
            runs,
            "--out",
            dir.path().to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(&format!("--runs {runs}: expected 1 to 10000000")),
            "{err}"
        );
        assert!(!dir.path().join("runs.jsonl").exists());
    }
}
