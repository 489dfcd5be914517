//! Issue 26, item 6 (the robot and CLI parts): a failed write to stderr panicked
//! (`2>/dev/full`); `<mimic>` off the chain and a `<model>` root were accepted silently.
//!
//! A write to stderr that fails is dropped and the exit status still tells; an off-chain
//! `<mimic>` joint is held where it follows its target at rest (a target on the chain,
//! or none, is refused); an SDFormat, MJCF or xacro file given as a URDF is named for
//! what it is.

mod common;

use clearance::robot::{Robot, RobotError};
use std::process::{Command, Stdio};

const FILE: &str = "silent.urdf";

fn load(text: &str, tip: Option<&str>) -> Result<Robot, RobotError> {
    Robot::from_urdf_str(text, FILE, None, tip)
}

/// Runs the binary with stderr on /dev/full (every write to it fails with ENOSPC).
#[cfg(target_os = "linux")]
fn with_stderr_full(args: &[&str]) -> std::process::Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    Command::new(env!("CARGO_BIN_EXE_clearance"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .stdout(Stdio::null())
        .stderr(full)
        .output()
        .unwrap()
}

#[test]
#[cfg(target_os = "linux")]
fn a_failed_write_to_stderr_does_not_panic() {
    // an error report (exit 2) that cannot be written: still exit 2, not a panic's 101
    let o = with_stderr_full(&["check", "no/such/world.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let o = with_stderr_full(&["robot", "no/such.urdf"]);
    assert_eq!(o.status.code(), Some(2));
    // a qp line with an error goes to stdout and stderr; stderr failing changes nothing
    let dir = tempfile::tempdir().unwrap();
    let qps = dir.path().join("q.jsonl");
    std::fs::write(&qps, "not json\n").unwrap();
    let o = with_stderr_full(&["qp", qps.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    // a run that succeeds writes nothing to stderr, and one that warns keeps its status
    let out = dir.path().join("run");
    let o = with_stderr_full(&[
        "run",
        "worlds/paper_circle.toml",
        "--set",
        "task.duration=0.02",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{:?}", o.status);
}

/// An arm (chain: base → arm) with two fingers off the chain, both prismatic along x
/// from 0.4 m up the arm: `finger1` in [0, 0.04], `finger2` with `mimic`.
fn fingers(mimic: &str) -> String {
    let finger = |name: &str, lower: &str, tag: &str| {
        format!(
            r#"<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="{name}_joint" type="prismatic"><origin xyz="0 0 0.4"/><parent link="arm"/><child link="{name}"/>
    <axis xyz="1 0 0"/><limit lower="{lower}" upper="0.05" velocity="1" effort="1"/>{tag}</joint>"#
        )
    };
    format!(
        r#"<robot name="t"><link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 0.2"/><mass value="2"/><inertia ixx="0.03" iyy="0.03" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  {}
  {}
</robot>"#,
        finger("finger1", "0", ""),
        finger("finger2", "-0.05", mimic)
    )
}

#[test]
fn an_off_chain_mimic_joint_is_held_where_it_follows_its_target_at_rest() {
    // finger1 rests at 0; finger2 = 0.02 + (-1) × 0 = 0.02 m along x
    let r = load(
        &fingers(r#"<mimic joint="finger1_joint" multiplier="-1" offset="0.02"/>"#),
        Some("arm"),
    )
    .unwrap();
    let arm = &r.links[1];
    assert_eq!(arm.carried, ["finger1", "finger2"]);
    // mass 2 at z 0.2, 1 at (0, 0, 0.4), 1 at (0.02, 0, 0.4)
    let com = arm.inertial.com;
    assert!((arm.inertial.mass - 4.0).abs() < 1e-12);
    assert!((com.x - 0.005).abs() < 1e-12, "{com}");
    assert!((com.z - 0.3).abs() < 1e-12, "{com}");
    // without the mimic, finger2 rests at 0 like finger1
    let r = load(&fingers(""), Some("arm")).unwrap();
    assert!(r.links[1].inertial.com.x.abs() < 1e-12);
}

#[test]
fn an_off_chain_mimic_of_no_joint_or_a_huge_multiplier_is_refused() {
    let e = load(&fingers(r#"<mimic joint="nowhere"/>"#), Some("arm")).unwrap_err();
    assert!(
        matches!(&e, RobotError::MimicTarget { joint, mimics, .. } if joint == "finger2_joint" && mimics == "nowhere"),
        "{e:?}"
    );
    assert!(e.to_string().starts_with(FILE), "{e}");
    let e = load(
        &fingers(r#"<mimic joint="finger1_joint" multiplier="1e9"/>"#),
        Some("arm"),
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("<mimic multiplier>") && e.to_string().contains("≤ 1e6"),
        "{e}"
    );
}

#[test]
fn sdformat_mjcf_and_xacro_files_are_named_for_what_they_are() {
    let cases: [(&str, &str, &str); 4] = [
        (
            r#"<?xml version="1.0"?><sdf version="1.7"><model name="m"><link name="a"/></model></sdf>"#,
            "sdf",
            "SDFormat",
        ),
        (
            "<?xml version=\"1.0\"?>\n<!-- an SDF model.sdf -->\n<model name=\"m\"><link name=\"a\"/></model>",
            "model",
            "SDFormat",
        ),
        (
            r#"<mujoco model="arm"><worldbody><body name="a"/></worldbody></mujoco>"#,
            "mujoco",
            "MJCF (MuJoCo)",
        ),
        ("<COLLADA version=\"1.4.1\"/>", "COLLADA", "COLLADA mesh"),
    ];
    for (text, root, looks) in cases {
        let e = load(text, None).unwrap_err();
        assert!(
            matches!(&e, RobotError::NotUrdf { root: r, .. } if r == root),
            "{root}: {e:?}"
        );
        let msg = e.to_string();
        for p in [
            FILE,
            "not a URDF",
            &format!("<{root}>"),
            looks,
            "expected <robot>",
        ] {
            assert!(msg.contains(p), "{root}: {p} not in {msg}");
        }
        assert!(!msg.contains("root link"), "{msg}");
    }
    let xacro = r#"<?xml version="1.0"?>
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="l" value="0.3"/>
  <link name="base"/>
</robot>"#;
    let e = load(xacro, None).unwrap_err();
    assert!(
        matches!(&e, RobotError::Xacro { line: 3, element, .. } if element == "xacro:property"),
        "{e:?}"
    );
    assert!(e.to_string().contains("xacro FILE > robot.urdf"), "{e}");
    // an expanded URDF that keeps the xacro namespace on its root is a URDF
    let expanded = r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="base"/><link name="a"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
  <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"#;
    assert_eq!(load(expanded, None).unwrap().dof(), 1);
}

#[test]
fn the_cli_names_an_mjcf_file_given_as_a_urdf() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("arm.xml");
    std::fs::write(&path, r#"<mujoco model="arm"><worldbody/></mujoco>"#).unwrap();
    let o = common::clearance(&["robot", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let flat = err.replace('│', " ");
    let flat = flat.split_whitespace().collect::<Vec<_>>().join(" ");
    for p in ["arm.xml", "not a URDF", "<mujoco>", "MJCF"] {
        assert!(flat.contains(p), "{p} not in {flat}");
    }
}

#[test]
fn a_text_file_that_is_not_xml_is_named_so() {
    for text in ["hello world\n", "", "# a comment, no tags\n"] {
        let e = load(text, None).unwrap_err().to_string();
        assert!(
            e.contains("no XML element in it: a URDF is an XML file whose root element is <robot>"),
            "{text:?}: {e}"
        );
    }
}
