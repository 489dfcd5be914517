//! Issue 26, item 3: a 1e200 box in a URDF panicked in parry (exit 101), a 1e160 joint
//! origin "completed" with tracking error inf, 1e300 spheres and 2e8 m meshes were judged
//! collision free; `--shard 0/1000000000000` made stress-report allocate 8 TB, `--jobs
//! 100000` spawned threads; self-collision pair selection was O(n³).
//!
//! Every length, angle, mass and limit of a URDF or mesh obeys the world's rule (finite,
//! magnitude ≤ 1e6, one constant: `clearance::input::MAX_INPUT_MAGNITUDE`); chains, shard and
//! job counts have stated limits; each refusal names the file, the element and the limit.

mod common;

use clearance::input::MAX_INPUT_MAGNITUDE;
use clearance::physics::SceneShapes;
use clearance::robot::{MAX_CHAIN_JOINTS, Robot, RobotError};
use common::clearance;

const FILE: &str = "sizes.urdf";

/// A one-joint arm: `geometry` in the link's collision, `origin` the joint's xyz.
fn arm(geometry: &str, origin: &str) -> String {
    format!(
        r#"<robot name="t"><link name="base"/>
  <link name="arm"><collision><origin xyz="0 0 0.2"/><geometry>{geometry}</geometry></collision></link>
  <joint name="shoulder" type="revolute"><origin xyz="{origin}"/><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>"#
    )
}

fn refused(text: &str, parts: &[&str]) -> RobotError {
    let e = Robot::from_urdf_str(text, FILE, None, None).expect_err("expected a refusal");
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{FILE}: ")), "{msg}");
    for p in parts {
        assert!(msg.contains(p), "{p:?} not in: {msg}");
    }
    e
}

#[test]
fn the_rule_is_the_worlds_one_constant() {
    assert_eq!(MAX_INPUT_MAGNITUDE, 1e6);
}

#[test]
fn huge_primitives_are_refused_naming_link_shape_and_limit() {
    let box_ = r#"<box size="1e200 1 1"/>"#;
    let e = refused(
        &arm(box_, "0 0 0.1"),
        &["link 'arm'", "box", "≤ 1e6 m", "1e200"],
    );
    assert!(matches!(e, RobotError::BadShape { .. }), "{e:?}");
    for g in [
        r#"<sphere radius="1e300"/>"#,
        r#"<cylinder radius="0.1" length="2e6"/>"#,
        r#"<capsule radius="0.1" length="1e7"/>"#,
    ] {
        refused(&arm(g, "0 0 0.1"), &["link 'arm'", "≤ 1e6 m"]);
    }
    // at the limit it loads
    Robot::from_urdf_str(
        &arm(r#"<sphere radius="1e6"/>"#, "0 0 0.1"),
        FILE,
        None,
        None,
    )
    .unwrap();
}

#[test]
fn a_huge_joint_origin_is_refused_naming_joint_and_field() {
    let e = refused(
        &arm(r#"<sphere radius="0.1"/>"#, "1e160 0 0"),
        &["joint 'shoulder'", "<origin xyz>", "≤ 1e6", "1e160"],
    );
    assert!(
        matches!(&e, RobotError::JointOutOfRange { joint, max, .. } if joint == "shoulder" && *max == 1e6),
        "{e:?}"
    );
    // a NaN is still a non-finite error
    let e = refused(
        &arm(r#"<sphere radius="0.1"/>"#, "NaN 0 0"),
        &["must be finite"],
    );
    assert!(matches!(e, RobotError::NonFiniteJoint { .. }), "{e:?}");
}

#[test]
fn collision_origins_masses_and_limits_obey_the_rule() {
    let text = arm(r#"<sphere radius="0.1"/>"#, "0 0 0.1");
    refused(
        &text.replace(r#"<origin xyz="0 0 0.2"/>"#, r#"<origin xyz="0 0 2e6"/>"#),
        &["link 'arm'", "<collision><origin xyz>", "≤ 1e6"],
    );
    refused(
        &text.replace(r#"effort="1""#, r#"effort="1e9""#),
        &["joint 'shoulder'", "effort", "≤ 1e6"],
    );
    refused(
        &text.replace(r#"upper="1""#, r#"upper="1e7""#),
        &["joint 'shoulder'", "lower < upper", "≤ 1e6"],
    );
    refused(
        &text.replace(
            "<collision>",
            r#"<inertial><mass value="1e7"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial><collision>"#,
        ),
        &["link 'arm'", "<mass value>", "≤ 1e6 kg"],
    );
}

#[test]
fn a_mesh_placed_beyond_the_range_is_refused_naming_the_vertex() {
    let cube = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/hostile_meshes/valid_cube.stl"
    );
    let mesh = |scale: &str| {
        arm(
            &format!(r#"<mesh filename="{cube}" scale="{scale}"/>"#),
            "0 0 0.1",
        )
    };
    // 0.5 m × 4e5 = 2e5 m: within the range
    Robot::from_urdf_str(&mesh("4e5 4e5 4e5"), FILE, None, None).unwrap();
    // 0.5 m × 4e6 = 2e6 m: beyond it
    refused(
        &mesh("4e6 4e6 4e6"),
        &["link 'arm'", "<mesh scale>", "≤ 1e6"],
    );
    // within the scale rule, but placed 9e5 m out: a corner at 1.4e6 m
    let far = mesh("1e6 1 1").replace(r#"<origin xyz="0 0 0.2"/>"#, r#"<origin xyz="9e5 0 0"/>"#);
    let e = refused(&far, &["link 'arm'", "valid_cube.stl", "vertex", "≤ 1e6 m"]);
    assert!(matches!(e, RobotError::MeshRead { .. }), "{e:?}");
}

#[test]
fn the_cli_refuses_a_1e200_box_with_exit_2_instead_of_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("box.urdf");
    std::fs::write(&urdf, arm(r#"<box size="1e200 1 1"/>"#, "0 0 0.1")).unwrap();
    let world = dir.path().join("w.toml");
    std::fs::write(
        &world,
        format!(
            "name = \"w\"\n[robot]\nurdf = \"{}\"\ninitial_joints = [0.0]\n[task]\ntype = \"hold\"\nduration = 0.01\n",
            urdf.display()
        ),
    )
    .unwrap();
    let out_dir = dir.path().join("o");
    let w = world.to_str().unwrap();
    for args in [
        vec!["check", w],
        vec!["run", w, "--out", out_dir.to_str().unwrap()],
    ] {
        let command = args[0];
        let out = clearance(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {err}");
        for p in ["box.urdf", "link 'arm'", "box", "1e6"] {
            assert!(err.contains(p), "{command}: {p} not in {err}");
        }
    }
}

/// A chain of `n` revolute joints, each link a capsule 0.1 m long along z.
fn long_chain(n: usize) -> String {
    let mut s = String::from("<robot name=\"snake\">\n<link name=\"l0\"/>\n");
    for k in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{k}\"><collision><origin xyz=\"0 0 0.05\"/><geometry><capsule radius=\"0.01\" length=\"0.06\"/></geometry></collision></link>\n<joint name=\"j{k}\" type=\"revolute\"><origin xyz=\"0 0 0.1\"/><parent link=\"l{}\"/><child link=\"l{k}\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>\n",
            k - 1
        ));
    }
    s + "</robot>\n"
}

#[test]
fn a_chain_over_the_joint_limit_is_refused_naming_its_ends() {
    assert_eq!(MAX_CHAIN_JOINTS, 500);
    let e = refused(
        &long_chain(20_000),
        &["from 'l0' to 'l20000'", "20000 joints", "at most 500"],
    );
    assert!(
        matches!(
            e,
            RobotError::ChainTooLong {
                joints: 20_000,
                max: 500,
                ..
            }
        ),
        "{e:?}"
    );
    // the same file with a tip within the limit loads
    let r = Robot::from_urdf_str(&long_chain(20_000), FILE, None, Some("l500")).unwrap();
    assert_eq!(r.dof(), 500);
}

#[test]
fn self_collision_pairs_of_the_longest_chain_are_found_in_quadratic_time() {
    // 500 links: 124 251 candidate pairs, each now O(1) to count joints between and a
    // bounding-sphere test before any exact query (was a count over the joints between:
    // O(n³), hours at 20 000). Measured on the test machine: well under a second.
    let r = Robot::from_urdf_str(&long_chain(MAX_CHAIN_JOINTS), FILE, None, None).unwrap();
    let shapes = SceneShapes::new(&r, &[]);
    // a straight snake: every pair two or more joints apart is apart at the zero pose
    let n = r.links.len() - 1; // l0 has no shapes
    assert_eq!(shapes.self_pairs.len(), (n - 1) * (n - 2) / 2);
    assert!(shapes.self_pairs.iter().all(|&(a, b)| b >= a + 2));
}

#[test]
fn shard_and_job_counts_have_limits() {
    let o = clearance(&[
        "stress",
        "worlds/stress_moving.toml",
        "--shard",
        "0/1000000000000",
        "--runs",
        "1",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("at most 100000"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = clearance(&[
        "stress",
        "worlds/stress_moving.toml",
        "--runs",
        "1",
        "--jobs",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--jobs 100000: expected 1 to 1024"), "{err}");
    assert!(!out.join("runs.jsonl").exists());
}

#[test]
fn stress_report_refuses_a_shard_count_past_the_limit_without_allocating() {
    // a sweep folder whose sweep.json claims a trillion shards (hand-made: stress itself
    // refuses such a count)
    let dir = tempfile::tempdir().unwrap();
    let shard = dir.path().join("s");
    std::fs::create_dir_all(&shard).unwrap();
    let o = clearance(&[
        "stress",
        "worlds/stress_fast.toml",
        "--runs",
        "1",
        "--jobs",
        "1",
        "--out",
        shard.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let path = shard.join("sweep.json");
    let mut sweep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    sweep["shard"] = serde_json::json!([0u64, 1_000_000_000_000u64]);
    std::fs::write(&path, sweep.to_string()).unwrap();
    let merged = dir.path().join("m");
    let o = clearance(&[
        "stress-report",
        shard.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    // (the message may be wrapped)
    for p in ["shard count of 1000000000000", "at most 100000"] {
        assert!(err.contains(p), "{p} not in {err}");
    }
    assert!(!merged.join("summary.json").exists());
}

#[test]
fn convex_decomposition_refuses_a_mesh_past_its_triangle_limit() {
    use clearance::physics::MAX_DECOMPOSITION_TRIANGLES;
    // a closed fan-free band: a cylinder side of n quads, capped by two polygons
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("drum.obj");
    let quads = MAX_DECOMPOSITION_TRIANGLES / 2 + 1; // 2 triangles each, caps on top
    let mut text = String::new();
    for k in 0..quads {
        let a = std::f64::consts::TAU * k as f64 / quads as f64;
        let (x, y) = (0.1 * a.cos(), 0.1 * a.sin());
        text.push_str(&format!("v {x} {y} 0\nv {x} {y} 0.1\n"));
    }
    for k in 0..quads {
        let (a, b) = (2 * k + 1, 2 * ((k + 1) % quads) + 1);
        text.push_str(&format!("f {a} {b} {}\nf {a} {} {}\n", b + 1, b + 1, a + 1));
    }
    std::fs::write(&mesh, text).unwrap();
    let urdf = dir.path().join("drum.urdf");
    std::fs::write(
        &urdf,
        arm(
            &format!(r#"<mesh filename="{}"/>"#, mesh.display()),
            "0 0 0.1",
        ),
    )
    .unwrap();
    let world = |decompose: bool| {
        let path = dir.path().join(format!("w{decompose}.toml"));
        std::fs::write(
            &path,
            format!(
                "name = \"w\"\n[robot]\nurdf = \"{}\"\nconvex_decomposition = {decompose}\ninitial_joints = [0.0]\n[task]\ntype = \"hold\"\nduration = 0.01\n",
                urdf.display()
            ),
        )
        .unwrap();
        path
    };
    let e = clearance::World::load(world(true)).unwrap_err().to_string();
    for p in [
        "link 'arm'",
        "drum.obj",
        &format!("{} triangles", 2 * quads),
        &format!("at most {MAX_DECOMPOSITION_TRIANGLES}"),
    ] {
        assert!(e.contains(p), "{p} not in {e}");
    }
    // its hull alone is fine
    clearance::World::load(world(false)).unwrap();
}
