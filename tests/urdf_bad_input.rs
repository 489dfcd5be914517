//! The URDF loader under bad input: every class of malformed or hostile file is refused
//! with its own `RobotError` naming the file (and the joint or link), never a panic, a
//! hang or a silent default. A property test mutates the bundled PA10 at random.

use clearance::robot::{Geometry, JointKind, MAX_URDF_BYTES, MAX_XML_DEPTH, Robot, RobotError};
use nalgebra::Vector3;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

/// The name the string loader is given; every message must start with it.
const FILE: &str = "bad_input.urdf";

/// A two-link arm whose every number is a `{key}` placeholder (see [`arm`]).
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="t">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="{inertial_xyz}" rpy="{inertial_rpy}"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>
    </inertial>
    <collision>
      <origin xyz="{collision_xyz}" rpy="{collision_rpy}"/>
      <geometry>{geometry}</geometry>
    </collision>
  </link>
  <joint name="shoulder" type="{type}">
    <origin xyz="{origin_xyz}" rpy="{origin_rpy}"/>
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="{axis}"/>
    <limit lower="{lower}" upper="{upper}" velocity="{velocity}" effort="{effort}"/>
  </joint>
</robot>
"#;

const DEFAULTS: [(&str, &str); 20] = [
    ("inertial_xyz", "0 0 0.2"),
    ("inertial_rpy", "0 0 0"),
    ("mass", "2"),
    ("ixx", "0.03"),
    ("ixy", "0"),
    ("ixz", "0"),
    ("iyy", "0.03"),
    ("iyz", "0"),
    ("izz", "0.004"),
    ("collision_xyz", "0 0 0.2"),
    ("collision_rpy", "0 0 0"),
    ("geometry", r#"<capsule radius="0.05" length="0.4"/>"#),
    ("type", "revolute"),
    ("origin_xyz", "0 0 0.1"),
    ("origin_rpy", "0 0 0"),
    ("axis", "0 0 1"),
    ("lower", "-1"),
    ("upper", "1"),
    ("velocity", "2"),
    ("effort", "10"),
];

/// [`ARM`] with `overrides` in place of the defaults.
fn arm(overrides: &[(&str, &str)]) -> String {
    let mut text = ARM.to_string();
    for (key, default) in DEFAULTS {
        let value = overrides
            .iter()
            .find(|(k, _)| *k == key)
            .map_or(default, |(_, v)| v);
        text = text.replace(&format!("{{{key}}}"), value);
    }
    assert!(!text.contains('{'), "unknown placeholder in {overrides:?}");
    text
}

fn load(text: &str) -> Result<Robot, RobotError> {
    Robot::from_urdf_str(text, FILE, None, None)
}

/// The error `text` must give; its message must start with the file and contain `names`.
fn refused(text: &str, base: Option<&str>, names: &[&str]) -> RobotError {
    let e = Robot::from_urdf_str(text, FILE, base, None).expect_err("expected an error");
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{FILE}: ")), "{msg}");
    for n in names {
        assert!(msg.contains(n), "message lacks {n:?}: {msg}");
    }
    e
}

/// Runs `f` on its own thread and fails the test if it has not returned in 10 s,
/// so that a loader that hangs fails instead of blocking the whole test run.
fn within<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(10)) {
        Ok(v) => v,
        Err(RecvTimeoutError::Timeout) => panic!("{what} did not return within 10 s"),
        Err(RecvTimeoutError::Disconnected) => panic!("{what} panicked"),
    }
}

#[test]
fn the_template_arm_loads() {
    let r = load(&arm(&[])).unwrap();
    assert_eq!(r.dof(), 1);
    assert_eq!(r.links[1].inertial.mass, 2.0);
}

// 1. cycles and links with two parents

/// base → x, plus a loop a → b → a that the default chain never visits.
const LOOP: &str = r#"<robot name="t">
  <link name="base"/><link name="x"/><link name="a"/><link name="b"/>
  <joint name="j0" type="revolute"><parent link="base"/><child link="x"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>
</robot>"#;

#[test]
fn joint_cycle_is_refused_and_does_not_hang() {
    let e = refused(LOOP, None, &["cycle", "a → b → a", "joint 'ab'"]);
    assert!(matches!(e, RobotError::Cycle { .. }), "{e:?}");
    // a base inside the loop used to send the leaf search round it forever
    let e = within("loading from a base inside a cycle", || {
        Robot::from_urdf_str(LOOP, FILE, Some("a"), None)
    })
    .unwrap_err();
    assert!(matches!(e, RobotError::Cycle { .. }), "{e:?}");
    // a joint that is its own loop
    let text = LOOP.replace(r#"<child link="b"/>"#, r#"<child link="a"/>"#);
    let text = text.replace(
        r#"<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
        "",
    );
    let e = refused(&text, None, &["joint 'ab'", "a → a"]);
    assert!(matches!(e, RobotError::Cycle { .. }), "{e:?}");
}

#[test]
fn link_with_two_parent_joints_is_refused() {
    let text = r#"<robot name="t">
      <link name="base"/><link name="a"/><link name="b"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <joint name="j2" type="fixed"><parent link="base"/><child link="b"/></joint>
      <joint name="j3" type="fixed"><parent link="b"/><child link="a"/></joint>
    </robot>"#;
    let e = refused(
        text,
        None,
        &["link 'a'", "'j1'", "'j3'", "one parent joint"],
    );
    assert!(matches!(e, RobotError::TwoParents { .. }), "{e:?}");
}

// 2. nesting deep enough to overflow the XML parser's stack

/// [`ARM`] with `depth` nested unknown elements inside `<robot>`.
fn nested(depth: usize) -> String {
    let nest = format!("{}{}", "<x>".repeat(depth), "</x>".repeat(depth));
    arm(&[]).replace("</robot>", &format!("{nest}\n</robot>"))
}

#[test]
fn deep_xml_nesting_is_refused_before_parsing() {
    // 100 000 levels overflowed the stack inside the parser (an abort, not a panic)
    let e = refused(
        &nested(100_000),
        None,
        &["nested more than 256 levels", "line 22"],
    );
    assert!(
        matches!(
            e,
            RobotError::TooDeep {
                line: 22,
                max: 256,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(MAX_XML_DEPTH, 256);
    // just below the limit (the robot element is one level) still loads
    assert!(load(&nested(MAX_XML_DEPTH - 1)).is_ok());
    assert!(matches!(
        load(&nested(MAX_XML_DEPTH)),
        Err(RobotError::TooDeep { .. })
    ));
    // the limit is also safe where urdf-rs keeps and deserialises the nest: inside
    // <inertial> (robot, link, inertial, then 253 levels)
    let depth = MAX_XML_DEPTH - 3;
    let nest = format!("{}{}", "<x>".repeat(depth), "</x>".repeat(depth));
    let text = arm(&[]).replace("</inertial>", &format!("{nest}</inertial>"));
    assert_eq!(load(&text).unwrap().links[1].inertial.mass, 2.0);
    // tags in comments, CDATA and attribute values are not elements
    let noise = format!(
        "<!-- {} --><![CDATA[{}]]><y note=\"{}\"/>",
        "<a>".repeat(1000),
        "<b>".repeat(1000),
        "&lt;c>".repeat(1000)
    );
    let text = arm(&[]).replace("</robot>", &format!("{noise}</robot>"));
    assert!(load(&text).is_ok());
}

// 3. paths that are not regular files, and files too large

#[test]
fn directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = Robot::from_urdf_file(dir.path(), None, None).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, RobotError::NotAFile { .. }), "{e:?}");
    assert!(
        msg.starts_with(&dir.path().display().to_string()) && msg.contains("a directory"),
        "{msg}"
    );
}

#[cfg(unix)]
#[test]
fn dev_zero_is_refused_without_reading_it() {
    // read_to_string on /dev/zero never returned
    let e = within("loading /dev/zero", || {
        Robot::from_urdf_file("/dev/zero", None, None)
    })
    .unwrap_err();
    assert!(matches!(e, RobotError::NotAFile { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "/dev/zero: not a regular file (a character device); expected a URDF file"
    );
}

#[cfg(unix)]
#[test]
fn fifo_is_refused_without_opening_it() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("arm.urdf");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: mkfifo is not available");
        return;
    }
    // opening a FIFO for reading blocks until a writer comes
    let path = fifo.clone();
    let e = within("loading a FIFO", move || {
        Robot::from_urdf_file(path, None, None)
    })
    .unwrap_err();
    assert!(matches!(e, RobotError::NotAFile { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.starts_with(&fifo.display().to_string()) && msg.contains("a FIFO"),
        "{msg}"
    );
}

#[test]
fn oversized_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.urdf");
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(MAX_URDF_BYTES + 1).unwrap(); // sparse: no disk used
    let e = Robot::from_urdf_file(&path, None, None).unwrap_err();
    assert!(
        matches!(e, RobotError::TooLarge { size, max, .. } if size == MAX_URDF_BYTES + 1 && max == 64 << 20),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(&path.display().to_string()),
        "{e}"
    );
    // a regular file of sane size still loads through the same path
    std::fs::write(&path, arm(&[])).unwrap();
    assert_eq!(Robot::from_urdf_file(&path, None, None).unwrap().dof(), 1);
}

// 4. NaN and infinities anywhere the loader reads a number

#[test]
fn non_finite_numbers_are_refused_where_they_are() {
    type Check = fn(&RobotError) -> bool;
    let joint: Check = |e| matches!(e, RobotError::NonFiniteJoint { .. });
    let link: Check = |e| matches!(e, RobotError::NonFiniteLink { .. });
    let limit: Check = |e| matches!(e, RobotError::Limit { .. });
    let axis: Check = |e| matches!(e, RobotError::Axis { .. });
    let mass: Check = |e| matches!(e, RobotError::Mass { .. });
    let shape: Check = |e| matches!(e, RobotError::BadShape { .. });
    let cases: &[(&str, &str, Check, &[&str])] = &[
        (
            "origin_xyz",
            "NaN 0 0",
            joint,
            &["joint 'shoulder'", "<origin xyz>", "finite"],
        ),
        (
            "origin_rpy",
            "0 inf 0",
            joint,
            &["joint 'shoulder'", "<origin rpy>", "inf"],
        ),
        (
            "origin_xyz",
            "0 0 1e999",
            joint,
            &["joint 'shoulder'", "<origin xyz>"],
        ),
        (
            "axis",
            "NaN 0 1",
            axis,
            &["joint 'shoulder'", "<axis xyz>", "NaN"],
        ),
        (
            "axis",
            "0 -inf 0",
            axis,
            &["joint 'shoulder'", "<axis xyz>"],
        ),
        (
            "lower",
            "NaN",
            limit,
            &[
                "joint 'shoulder'",
                "lower = NaN",
                "lower < upper, both finite",
            ],
        ),
        (
            "lower",
            "-inf",
            limit,
            &["joint 'shoulder'", "lower = -inf"],
        ),
        ("upper", "inf", limit, &["joint 'shoulder'", "upper = inf"]),
        (
            "velocity",
            "inf",
            limit,
            &["joint 'shoulder'", "finite velocity > 0", "inf"],
        ),
        ("velocity", "NaN", limit, &["joint 'shoulder'", "velocity"]),
        (
            "effort",
            "inf",
            limit,
            &["joint 'shoulder'", "finite effort > 0", "inf"],
        ),
        ("effort", "NaN", limit, &["joint 'shoulder'", "effort"]),
        ("mass", "NaN", mass, &["link 'arm'", "<mass value>", "NaN"]),
        ("mass", "inf", mass, &["link 'arm'", "<mass value>"]),
        (
            "inertial_xyz",
            "0 NaN 0",
            link,
            &["link 'arm'", "<inertial><origin xyz>"],
        ),
        (
            "inertial_rpy",
            "inf 0 0",
            link,
            &["link 'arm'", "<inertial><origin rpy>"],
        ),
        ("ixx", "NaN", link, &["link 'arm'", "<inertia ixx>"]),
        ("ixy", "inf", link, &["link 'arm'", "<inertia ixy>"]),
        ("izz", "-inf", link, &["link 'arm'", "<inertia izz>"]),
        (
            "collision_xyz",
            "0 0 NaN",
            link,
            &["link 'arm'", "<collision><origin xyz>"],
        ),
        (
            "collision_rpy",
            "0 0 inf",
            link,
            &["link 'arm'", "<collision><origin rpy>"],
        ),
        (
            "geometry",
            r#"<sphere radius="NaN"/>"#,
            shape,
            &["link 'arm'", "sphere", "finite radius"],
        ),
        (
            "geometry",
            r#"<box size="0.1 inf 0.1"/>"#,
            shape,
            &["link 'arm'", "box", "finite sizes"],
        ),
        (
            "geometry",
            r#"<cylinder radius="0.1" length="NaN"/>"#,
            shape,
            &["link 'arm'", "cylinder"],
        ),
        (
            "geometry",
            r#"<capsule radius="0.1" length="inf"/>"#,
            shape,
            &["link 'arm'", "capsule"],
        ),
    ];
    for &(key, value, check, names) in cases {
        let e = refused(&arm(&[(key, value)]), None, names);
        assert!(check(&e), "{key} = {value}: {e:?}");
    }
    // a continuous joint ignores its position limits, but not its speed and effort
    let e = refused(
        &arm(&[
            ("type", "continuous"),
            ("lower", "NaN"),
            ("velocity", "inf"),
        ]),
        None,
        &["joint 'shoulder'", "velocity"],
    );
    assert!(limit(&e), "{e:?}");
    // huge but finite values inside the tensor that would overflow once rotated:
    // refused by the 1e6 rule before that
    let e = refused(
        &arm(&[
            ("mass", "0"),
            ("ixx", "1.7e308"),
            ("iyy", "1.7e308"),
            ("izz", "1.7e308"),
            ("ixy", "1.7e308"),
            ("ixz", "1.7e308"),
            ("iyz", "1.7e308"),
            ("inertial_rpy", "0.7 0.7 0.7"),
        ]),
        None,
        &["link 'arm'", "<inertia ixx>", "≤ 1e6", "1.7e308"],
    );
    assert!(
        matches!(&e, RobotError::LinkOutOfRange { link, max, .. } if link == "arm" && *max == 1e6),
        "{e:?}"
    );
}

#[test]
fn joint_position_range_must_be_ordered() {
    for (lower, upper) in [("1", "-1"), ("0.5", "0.5")] {
        let e = refused(
            &arm(&[("lower", lower), ("upper", upper)]),
            None,
            &["joint 'shoulder'", "lower < upper"],
        );
        assert!(matches!(e, RobotError::Limit { .. }), "{e:?}");
    }
    for (key, value) in [
        ("velocity", "0"),
        ("velocity", "-1"),
        ("effort", "0"),
        ("effort", "-3"),
    ] {
        let e = refused(
            &arm(&[(key, value)]),
            None,
            &["joint 'shoulder'", key, "> 0"],
        );
        assert!(
            matches!(e, RobotError::Limit { .. }),
            "{key} = {value}: {e:?}"
        );
    }
}

// 5. physical ranges: mass, inertia, geometry sizes

#[test]
fn negative_mass_is_refused_and_zero_means_massless() {
    let e = refused(&arm(&[("mass", "-1")]), None, &["link 'arm'", "≥ 0", "-1"]);
    assert!(matches!(e, RobotError::Mass { .. }), "{e:?}");
    // massless: the tensor is not used (the simulator gives such links a small mass)
    let r = load(&arm(&[
        ("mass", "0"),
        ("ixx", "0"),
        ("iyy", "0"),
        ("izz", "0"),
    ]))
    .unwrap();
    assert_eq!(r.links[1].inertial.mass, 0.0);
}

#[test]
fn inertia_must_be_positive_definite_and_obey_the_triangle_inequality() {
    let bad: &[(&[(&str, &str)], &str)] = &[
        (
            &[("ixx", "0"), ("iyy", "0"), ("izz", "0")],
            "ixx, iyy, izz > 0",
        ),
        (&[("ixx", "-0.03")], "ixx, iyy, izz > 0"),
        (&[("izz", "0")], "ixx, iyy, izz > 0"),
        // moments 1, 1, 3: no body has them
        (
            &[("ixx", "1"), ("iyy", "1"), ("izz", "3")],
            "at most the sum",
        ),
        // positive diagonal, but an eigenvalue of -1
        (
            &[("ixx", "1"), ("iyy", "1"), ("izz", "1"), ("ixy", "2")],
            "expected all > 0",
        ),
    ];
    for (overrides, problem) in bad {
        let e = refused(&arm(overrides), None, &["link 'arm'", "<inertia>", problem]);
        assert!(
            matches!(e, RobotError::Inertia { .. }),
            "{overrides:?}: {e:?}"
        );
    }
    let good: &[&[(&str, &str)]] = &[
        // a thin plate written with rounded moments: izz a hair over ixx + iyy
        &[("ixx", "0.0833"), ("iyy", "0.0833"), ("izz", "0.1667")],
        // a valid tensor given in rotated axes, off-diagonal terms and all
        &[("ixx", "2"), ("iyy", "2"), ("izz", "1"), ("ixy", "0.5")],
        // large (within the 1e6 rule) and tiny but consistent
        &[("ixx", "1e6"), ("iyy", "1e6"), ("izz", "1e6")],
        &[("ixx", "1e-300"), ("iyy", "1e-300"), ("izz", "1e-300")],
    ];
    for overrides in good {
        load(&arm(overrides)).unwrap_or_else(|e| panic!("{overrides:?}: {e}"));
    }
}

#[test]
fn geometry_sizes_must_be_positive() {
    for geometry in [
        r#"<sphere radius="0"/>"#,
        r#"<sphere radius="-0.1"/>"#,
        r#"<box size="0.1 0 0.1"/>"#,
        r#"<cylinder radius="0.1" length="-1"/>"#,
        r#"<capsule radius="0" length="0.2"/>"#,
    ] {
        let e = refused(
            &arm(&[("geometry", geometry)]),
            None,
            &["link 'arm'", "> 0"],
        );
        assert!(
            matches!(e, RobotError::BadShape { .. }),
            "{geometry}: {e:?}"
        );
    }
}

// 6. joint axes

#[test]
fn zero_or_tiny_axis_is_refused_and_others_are_normalised() {
    for axis in ["0 0 0", "1e-300 1e-300 0", "0 0 1e-13", "-0 0 0"] {
        let e = refused(
            &arm(&[("axis", axis)]),
            None,
            &["joint 'shoulder'", "non-zero"],
        );
        assert!(matches!(e, RobotError::Axis { .. }), "{axis}: {e:?}");
    }
    let axis_of = |axis: &str| load(&arm(&[("axis", axis)])).unwrap().joints()[0].axis;
    assert_eq!(axis_of("0 0 2").into_inner(), Vector3::z());
    // long finite axes used to overflow to ∞ in the norm and come out as zero
    let a = axis_of("1e308 1e308 0");
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (a.x - h).abs() < 1e-15 && (a.y - h).abs() < 1e-15 && a.z == 0.0,
        "{a:?}"
    );
    let a = axis_of("0 3e-10 4e-10");
    assert!(
        (a.y - 0.6).abs() < 1e-15 && (a.z - 0.8).abs() < 1e-15,
        "{a:?}"
    );
}

// 7. duplicate names

#[test]
fn duplicate_link_and_joint_names_are_refused() {
    let text = arm(&[]).replace(
        r#"<link name="base"/>"#,
        r#"<link name="base"/><link name="arm"/>"#,
    );
    let e = refused(&text, None, &["link 'arm'", "more than once"]);
    assert!(matches!(e, RobotError::DuplicateLink { .. }), "{e:?}");
    let text = arm(&[]).replace(
        "</robot>",
        r#"<link name="hand"/><joint name="shoulder" type="fixed"><parent link="arm"/><child link="hand"/></joint></robot>"#,
    );
    let e = refused(&text, None, &["joint 'shoulder'", "more than once"]);
    assert!(matches!(e, RobotError::DuplicateJoint { .. }), "{e:?}");
}

#[test]
fn movable_joint_names_that_would_break_a_trace_column_are_refused() {
    for bad in ["a,b", "a&quot;b", "a[1]", "a]", "a&#10;b", " a", ""] {
        let text = arm(&[]).replace(
            r#"joint name="shoulder""#,
            &format!(r#"joint name="{bad}""#),
        );
        let e = refused(&text, None, &["becomes a trace.csv column"]);
        assert!(matches!(e, RobotError::JointName { .. }), "{bad}: {e:?}");
    }
    // a fixed joint never heads a column; dots, dashes and spaces inside are fine
    let text = arm(&[]).replace(r#"joint name="shoulder""#, r#"joint name="S 1.a-b""#);
    assert_eq!(load(&text).unwrap().dof(), 1);
    let text = arm(&[]).replace(
        "</robot>",
        r#"<link name="hand"/><joint name="x,y" type="fixed"><parent link="arm"/><child link="hand"/></joint></robot>"#,
    );
    assert_eq!(load(&text).unwrap().dof(), 1);
}

// 8. <mimic> joints, and the links that hang off the chain

/// [`ARM`] with a hand on a second revolute joint, `wrist`, holding `tag`.
fn with_wrist(tag: &str) -> String {
    arm(&[]).replace(
        "</robot>",
        &format!(
            r#"<link name="hand"/>
  <joint name="wrist" type="revolute"><parent link="arm"/><child link="hand"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/>{tag}</joint>
</robot>"#
        ),
    )
}

#[test]
fn a_chain_through_a_mimic_joint_is_refused_with_both_joints_named() {
    let text = with_wrist(r#"<mimic joint="shoulder" multiplier="2" offset="0.1"/>"#);
    let e = refused(
        &text,
        None,
        &[
            "joint 'wrist'",
            "mimics joint 'shoulder'",
            "<mimic>",
            "coupled joints are not supported",
        ],
    );
    assert!(
        matches!(&e, RobotError::Mimic { joint, mimics, .. } if joint == "wrist" && mimics == "shoulder"),
        "{e:?}"
    );
    // a chain that ends before it: the hand hangs off the arm but would move with the
    // shoulder, which a carried link cannot: refused, both joints named
    let e = Robot::from_urdf_str(&text, FILE, None, Some("arm")).unwrap_err();
    assert!(
        matches!(&e, RobotError::MimicOfChain { joint, mimics, .. } if joint == "wrist" && mimics == "shoulder"),
        "{e:?}"
    );
    for part in [
        "joint 'wrist' outside the chain",
        "mimics joint 'shoulder' in the chain",
    ] {
        assert!(e.to_string().contains(part), "{part} not in {e}");
    }
    // without the <mimic> the same chain has two joints
    assert_eq!(load(&with_wrist("")).unwrap().dof(), 2);
}

#[test]
fn the_bundled_panda_loads_with_its_mimic_finger_joint_outside_the_chain() {
    let panda = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/panda/panda.urdf");
    let r = Robot::from_urdf_file(panda, None, Some("panda_hand_tcp")).unwrap();
    assert_eq!(r.dof(), 7);
    // to the left finger the chain runs through panda_finger_joint1, which mimics
    // nothing, but the right finger (off the chain) mimics it: it would move with the
    // chain, and links off the chain are held still, so the chain is refused
    let e = Robot::from_urdf_file(panda, None, Some("panda_leftfinger")).unwrap_err();
    assert!(
        matches!(&e, RobotError::MimicOfChain { joint, mimics, .. }
            if joint == "panda_finger_joint2" && mimics == "panda_finger_joint1"),
        "{e:?}"
    );
    // the right finger's joint mimics the left finger's
    let e = Robot::from_urdf_file(panda, None, Some("panda_rightfinger")).unwrap_err();
    assert!(
        matches!(&e, RobotError::Mimic { joint, mimics, .. }
            if joint == "panda_finger_joint2" && mimics == "panda_finger_joint1"),
        "{e:?}"
    );
    assert!(e.to_string().starts_with(panda), "{e}");
}

#[test]
fn links_off_the_chain_are_checked_now_that_their_mass_counts() {
    // a hand on a prismatic grip below the arm, off the chain when the tip is the arm
    let hanging = |hand: &str, grip: &str| {
        let text = arm(&[]).replace(
            "</robot>",
            &format!(
                r#"<link name="hand">{hand}</link>
  <joint name="grip" type="prismatic"><parent link="arm"/><child link="hand"/>{grip}</joint>
</robot>"#
            ),
        );
        Robot::from_urdf_str(&text, FILE, None, Some("arm"))
    };
    let mass = |m: &str, ixx: &str| {
        format!(
            r#"<inertial><mass value="{m}"/>
            <inertia ixx="{ixx}" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>"#
        )
    };
    let limits = r#"<axis xyz="0 0 1"/><limit lower="0" upper="0.1" velocity="1" effort="1"/>"#;
    let good = hanging(&mass("1", "0.01"), limits).unwrap();
    assert_eq!(good.links[1].carried, ["hand"]);
    assert!((good.links[1].inertial.mass - 3.0).abs() < 1e-12);
    let e = hanging(&mass("-1", "0.01"), limits).unwrap_err();
    assert!(
        matches!(&e, RobotError::Mass { link, .. } if link == "hand"),
        "{e:?}"
    );
    let e = hanging(&mass("1", "0.05"), limits).unwrap_err();
    assert!(
        matches!(&e, RobotError::Inertia { link, .. } if link == "hand"),
        "{e:?}"
    );
    let e = hanging(
        &mass("1", "0.01"),
        &format!(r#"<origin xyz="0 NaN 0"/>{limits}"#),
    )
    .unwrap_err();
    assert!(
        matches!(&e, RobotError::NonFiniteJoint { joint, .. } if joint == "grip"),
        "{e:?}"
    );
    // held at its lower limit 0.05, so it needs an axis to slide along
    let e = hanging(
        &mass("1", "0.01"),
        r#"<axis xyz="0 0 0"/><limit lower="0.05" upper="0.1" velocity="1" effort="1"/>"#,
    )
    .unwrap_err();
    assert!(
        matches!(&e, RobotError::Axis { joint, .. } if joint == "grip"),
        "{e:?}"
    );
    // masses beyond the 1e6 rule (whose sum would not even be finite)
    let text = arm(&[("mass", "1e308")]).replace(
        "</robot>",
        &format!(
            r#"<link name="hand">{}</link>
  <joint name="grip" type="fixed"><parent link="arm"/><child link="hand"/></joint>
</robot>"#,
            mass("1e308", "0.01")
        ),
    );
    let e = Robot::from_urdf_str(&text, FILE, None, Some("arm")).unwrap_err();
    assert!(
        matches!(&e, RobotError::Mass { link, .. } if link == "arm"),
        "{e:?}"
    );
    assert!(e.to_string().contains("≤ 1e6 kg"), "{e}");
    // its collision shapes are not the chain's, so they are not even read
    let mesh = r#"<collision><geometry><mesh filename="nowhere.stl"/></geometry></collision>"#;
    let r = hanging(&format!("{}{mesh}", mass("1", "0.01")), limits).unwrap();
    assert_eq!(r.links[1].shapes.len(), 1, "the arm's own capsule");
}

// property: random mutations of the bundled PA10

const PA10: &str = include_str!("../urdf/pa10.urdf");
const MUTATED: &str = "pa10-mutated.urdf";

/// One random edit of URDF text; indices pick among the candidates in the current text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace one number inside an attribute value.
    Number(prop::sample::Index, &'static str),
    /// Remove one `name="value"` attribute.
    DeleteAttribute(prop::sample::Index),
    /// Repeat one element right after itself.
    DuplicateElement(prop::sample::Index),
    /// Remove one element.
    DropElement(prop::sample::Index),
    /// Cut the text short.
    Truncate(prop::sample::Index),
}

const REPLACEMENTS: [&str; 14] = [
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "-1",
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e-300",
    "123456789012345678901234567890",
    "2",
    "x",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let index = any::<prop::sample::Index>;
    prop_oneof![
        8 => (index(), prop::sample::select(&REPLACEMENTS[..])).prop_map(|(i, r)| Mutation::Number(i, r)),
        1 => index().prop_map(Mutation::DeleteAttribute),
        1 => index().prop_map(Mutation::DuplicateElement),
        1 => index().prop_map(Mutation::DropElement),
        1 => index().prop_map(Mutation::Truncate),
    ]
}

/// Byte ranges of the number tokens inside attribute values.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    attributes(text)
        .into_iter()
        .flat_map(|(_, (v0, v1))| {
            let value = &text[v0..v1];
            let mut out = Vec::new();
            let mut at = 0;
            for token in value.split(' ') {
                if !token.is_empty() && token.parse::<f64>().is_ok() {
                    out.push((v0 + at, v0 + at + token.len()));
                }
                at += token.len() + 1;
            }
            out
        })
        .collect()
}

/// For each `name="value"` attribute: its whole span (with the leading space) and the
/// span of its value.
fn attributes(text: &str) -> Vec<((usize, usize), (usize, usize))> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(p) = text[i..].find("=\"") {
        let eq = i + p;
        let v0 = eq + 2;
        let Some(len) = text[v0..].find('"') else {
            break;
        };
        let v1 = v0 + len;
        let mut n0 = eq;
        while n0 > 0 && (b[n0 - 1].is_ascii_alphanumeric() || b[n0 - 1] == b'_') {
            n0 -= 1;
        }
        if n0 > 0 && b[n0 - 1] == b' ' && n0 < eq {
            out.push(((n0 - 1, v1 + 1), (v0, v1)));
        }
        i = v1 + 1;
    }
    out
}

/// Byte spans of the elements (start tag to end tag, or a self-closing tag).
fn elements(text: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut open = Vec::new();
    let mut i = 0;
    while let Some(p) = text[i..].find('<') {
        let at = i + p;
        let Some(len) = text[at..].find('>') else {
            break;
        };
        let end = at + len + 1;
        let tag = &text[at..end];
        if tag.starts_with("<!") || tag.starts_with("<?") {
        } else if tag.starts_with("</") {
            if let Some(start) = open.pop() {
                out.push((start, end));
            }
        } else if tag.ends_with("/>") {
            out.push((at, end));
        } else {
            open.push(at);
        }
        i = end;
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    let splice = |(a, b): (usize, usize), with: &str| format!("{}{with}{}", &text[..a], &text[b..]);
    match m {
        Mutation::Number(i, with) => match numbers(text) {
            v if v.is_empty() => text.into(),
            v => splice(*i.get(&v), with),
        },
        Mutation::DeleteAttribute(i) => match attributes(text) {
            v if v.is_empty() => text.into(),
            v => splice(i.get(&v).0, ""),
        },
        Mutation::DuplicateElement(i) => match elements(text) {
            v if v.is_empty() => text.into(),
            v => {
                let (a, b) = *i.get(&v);
                splice((b, b), &text[a..b])
            }
        },
        Mutation::DropElement(i) => match elements(text) {
            v if v.is_empty() => text.into(),
            v => splice(*i.get(&v), ""),
        },
        Mutation::Truncate(i) => {
            let mut cut = i.index(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].into()
        }
    }
}

/// Everything numeric a loaded robot holds is finite (continuous joints' ±∞ position
/// limits aside), and sizes, masses, speeds and efforts are in range.
fn check_finite(r: &Robot) -> Result<(), String> {
    let finite = |what: String, vs: &[f64]| -> Result<(), String> {
        if vs.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(format!("{what}: {vs:?}"))
        }
    };
    for j in r.joints() {
        finite(
            format!("joint {} origin", j.name),
            j.origin.translation.vector.as_slice(),
        )?;
        finite(
            format!("joint {} rotation", j.name),
            j.origin.rotation.coords.as_slice(),
        )?;
        finite(format!("joint {} axis", j.name), j.axis.as_slice())?;
        if ((j.axis.norm() - 1.0).abs()) > 1e-12 {
            return Err(format!("joint {} axis not unit: {:?}", j.name, j.axis));
        }
        if let Some(l) = j.limits {
            finite(format!("joint {} limits", j.name), &[l.velocity, l.effort])?;
            if !(l.velocity > 0.0 && l.effort > 0.0) {
                return Err(format!("joint {} limits {l:?}", j.name));
            }
            if j.kind != JointKind::Continuous {
                finite(format!("joint {} range", j.name), &[l.lower, l.upper])?;
                if l.lower >= l.upper {
                    return Err(format!("joint {} range {l:?}", j.name));
                }
            }
        }
    }
    for l in &r.links {
        let i = &l.inertial;
        finite(format!("link {} mass", l.name), &[i.mass])?;
        if i.mass < 0.0 {
            return Err(format!("link {} mass {}", l.name, i.mass));
        }
        finite(format!("link {} com", l.name), i.com.coords.as_slice())?;
        finite(format!("link {} inertia", l.name), i.inertia.as_slice())?;
        for s in &l.shapes {
            finite(
                format!("link {} shape origin", l.name),
                s.origin.translation.vector.as_slice(),
            )?;
            finite(
                format!("link {} shape rotation", l.name),
                s.origin.rotation.coords.as_slice(),
            )?;
            let sizes: Vec<f64> = match &s.geometry {
                Geometry::Sphere { radius } => vec![*radius],
                Geometry::Box { half_extents } => half_extents.as_slice().to_vec(),
                Geometry::Cylinder {
                    radius,
                    half_length,
                } => vec![*radius, *half_length],
                Geometry::Capsule {
                    radius,
                    half_length,
                } => vec![*radius, half_length + 1.0],
                Geometry::Mesh { vertices, .. } => {
                    let c: Vec<f64> = vertices
                        .iter()
                        .flat_map(|p| p.coords.iter().copied())
                        .collect();
                    finite(format!("link {} mesh vertex", l.name), &c)?;
                    vec![vertices.len() as f64]
                }
            };
            finite(format!("link {} shape size", l.name), &sizes)?;
            if !sizes.iter().all(|&v| v > 0.0) {
                return Err(format!("link {} shape {:?}", l.name, s.geometry));
            }
        }
    }
    Ok(())
}

#[test]
fn mutated_pa10_loads_clean_or_fails_with_a_message_never_panics() {
    let config = Config {
        cases: 256,
        failure_persistence: None,
        ..Config::default()
    };
    // a fixed seed: the same 256 cases on every run and machine, whatever the environment
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[42; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let outcome = runner.run(&prop::collection::vec(mutation(), 1..4), |ms| {
        let text = ms.iter().fold(PA10.to_string(), |t, m| apply(&t, m));
        let result = std::panic::catch_unwind(|| Robot::from_urdf_str(&text, MUTATED, None, None));
        match result {
            Err(_) => Err(TestCaseError::fail("the loader panicked")),
            Ok(Ok(robot)) => check_finite(&robot).map_err(TestCaseError::fail),
            Ok(Err(e)) => {
                let msg = e.to_string();
                prop_assert!(
                    msg.contains(MUTATED),
                    "message without the file name: {msg}"
                );
                Ok(())
            }
        }
    });
    if let Err(e) = outcome {
        panic!("{e}");
    }
}

#[test]
fn mutations_do_change_the_text() {
    // guards the property test itself: every kind of mutation finds something to edit
    assert!(numbers(PA10).len() > 100);
    assert!(attributes(PA10).len() > 100);
    assert!(elements(PA10).len() > 50);
    let i = any::<prop::sample::Index>()
        .new_tree(&mut TestRunner::deterministic())
        .unwrap()
        .current();
    for m in [
        Mutation::Number(i, "NaN"),
        Mutation::DeleteAttribute(i),
        Mutation::DuplicateElement(i),
        Mutation::DropElement(i),
        Mutation::Truncate(i),
    ] {
        assert_ne!(apply(PA10, &m), PA10, "{m:?}");
    }
}
