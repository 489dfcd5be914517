//! The PA10-7C URDF and the kinematics: forward kinematics against the elbow, wrist and
//! tool positions of the chain the paper's data fits, Jacobians against finite
//! differences, and URDF errors.

mod common;

use common::pa10;

use clearance::robot::{Robot, RobotError};
use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const THETA0: [f64; 7] = [0.0, -PI / 4.0, 0.0, PI / 2.0, 0.0, -PI / 4.0, 0.0];

fn assert_near(p: Point3<f64>, want: [f64; 3], tol: f64, what: &str) {
    let d = (p - Point3::from(want)).norm();
    assert!(d < tol, "{what}: got {p:?}, want {want:?} (off by {d:e} m)");
}

#[test]
fn pa10_chain_has_seven_joints_with_limits() {
    let r = pa10();
    assert_eq!(r.dof(), 7);
    let names: Vec<_> = r.movable_joints().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["S1", "S2", "S3", "E1", "E2", "W1", "W2"]);
    let l = r.limits();
    assert!((l[0].upper.to_degrees() - 177.0).abs() < 0.01);
    assert!((l[1].upper.to_degrees() - 94.0).abs() < 0.01);
    assert_eq!(l[3].velocity, 2.0);
    assert_eq!(l[6].effort, 17.0);
    assert_eq!(r.links.last().unwrap().name, "tool");
}

#[test]
fn fk_at_zero_points_straight_up() {
    let r = pa10();
    assert_near(
        r.end_effector(&[0.0; 7]),
        [0.0, 0.0, 1.317],
        1e-4,
        "end effector",
    );
}

#[test]
fn fk_at_paper_initial_configuration() {
    let r = pa10();
    let f = r.forward(&THETA0);
    let elbow = r.link_index("E1_link").unwrap();
    let wrist = r.link_index("W1_link").unwrap();
    assert_near(f.link_origin(elbow), [-0.3182, 0.0, 0.6352], 1e-4, "elbow");
    assert_near(f.link_origin(wrist), [0.0212, 0.0, 0.9746], 1e-4, "wrist");
    assert_near(
        r.end_effector(&THETA0),
        [0.0212, 0.0, 1.0446],
        1e-4,
        "end effector",
    );
}

#[test]
fn point_jacobians_match_central_differences() {
    let r = pa10();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let h = 1e-6;
    for _ in 0..200 {
        let q: Vec<f64> = r
            .limits()
            .iter()
            .map(|l| rng.random_range(l.lower..l.upper))
            .collect();
        let link = rng.random_range(0..r.links.len());
        let local = Point3::new(
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.5),
        );
        let f = r.forward(&q);
        let p = f.links[link] * local;
        let j = f.point_jacobian(link, &p);
        for k in 0..r.dof() {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            let pp = r.forward(&qp).links[link] * local;
            let pm = r.forward(&qm).links[link] * local;
            let fd: Vector3<f64> = (pp - pm) / (2.0 * h);
            let err = (fd - j.column(k)).norm();
            assert!(err < 1e-6, "link {link} joint {k}: |J - FD| = {err:e}");
        }
    }
}

#[test]
fn end_effector_jacobian_has_no_zero_columns_and_inner_links_do() {
    let r = pa10();
    let f = r.forward(&THETA0);
    let ee = f.link_origin(r.tip());
    let je = f.point_jacobian(r.tip(), &ee);
    // W2 rotates about the hand's own axis, which passes through the tool point.
    assert!(je.column(6).norm() < 1e-12);
    assert!(je.column(5).norm() > 0.01);
    let upper_arm = r.link_index("S3_link").unwrap();
    let p = f.links[upper_arm] * Point3::new(0.06, 0.0, 0.2);
    let jc = f.point_jacobian(upper_arm, &p);
    for k in 3..7 {
        assert_eq!(
            jc.column(k).norm(),
            0.0,
            "joint {k} does not move the upper arm"
        );
    }
    assert!(jc.column(1).norm() > 0.1);
}

const TWO_LINK: &str = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="JTYPE"><parent link="b"/><child link="c"/><origin xyz="0 0 1"/>
    <axis xyz="0 1 0"/>LIMIT</joint>
</robot>"#;

fn two_link(jtype: &str, limit: &str) -> String {
    TWO_LINK.replace("JTYPE", jtype).replace("LIMIT", limit)
}

fn load(text: &str, base: Option<&str>, tip: Option<&str>) -> Result<Robot, RobotError> {
    Robot::from_urdf_str(text, "test.urdf", base, tip)
}

#[test]
fn continuous_and_prismatic_joints_load() {
    let r = load(
        &two_link("continuous", r#"<limit velocity="2" effort="3"/>"#),
        None,
        None,
    )
    .unwrap();
    assert_eq!(r.dof(), 2);
    assert!(r.limits()[1].upper.is_infinite());
    let r = load(
        &two_link(
            "prismatic",
            r#"<limit lower="0" upper="0.5" velocity="2" effort="3"/>"#,
        ),
        None,
        None,
    )
    .unwrap();
    assert_near(
        r.end_effector(&[0.0, 0.25]),
        [0.0, 0.25, 1.0],
        1e-12,
        "prismatic",
    );
}

#[test]
fn malformed_xml_is_a_parse_error_naming_the_file() {
    let e = load("<robot name='x'><link name='a'>", None, None).unwrap_err();
    assert!(matches!(e, RobotError::Parse { .. }), "{e:?}");
    assert!(e.to_string().starts_with("test.urdf:"), "{e}");
}

#[test]
fn missing_joint_limit_names_the_joint() {
    let e = load(&two_link("revolute", ""), None, None).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, RobotError::Limit { .. }), "{e:?}");
    assert!(
        msg.contains("joint 'j2'") && msg.contains("<limit>"),
        "{msg}"
    );
}

#[test]
fn unknown_link_lists_the_links() {
    let e = load(&two_link("fixed", ""), None, Some("hand")).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("no link named 'hand'") && msg.contains("a, b, c"),
        "{msg}"
    );
}

#[test]
fn a_missing_collision_mesh_is_named_with_its_link() {
    let text = two_link("fixed", "").replace(
        r#"<link name="c"/>"#,
        r#"<link name="c"><collision><geometry><mesh filename="hand.stl"/></geometry></collision></link>"#,
    );
    let e = load(&text, None, None).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("test.urdf")
            && msg.contains("link 'c'")
            && msg.contains("mesh")
            && msg.contains("hand.stl")
            && msg.contains("not found"),
        "{msg}"
    );
}

#[test]
fn branching_chain_needs_a_tip() {
    let text = two_link("fixed", "").replace(
        "</robot>",
        r#"<link name="d"/><joint name="j3" type="fixed"><parent link="b"/><child link="d"/></joint></robot>"#,
    );
    let e = load(&text, None, None).unwrap_err();
    assert!(e.to_string().contains("several leaves (c, d)"), "{e}");
    assert_eq!(load(&text, None, Some("d")).unwrap().links.len(), 3);
}

#[test]
fn unsupported_joint_type_and_tip_above_base() {
    let e = load(&two_link("floating", ""), None, None).unwrap_err();
    assert!(
        e.to_string().contains("joint 'j2' is of type floating"),
        "{e}"
    );
    let e = load(&two_link("fixed", ""), Some("c"), Some("a")).unwrap_err();
    assert!(e.to_string().contains("'a' is not below link 'c'"), "{e}");
}

#[test]
fn joint_vector_is_checked() {
    let r = pa10();
    assert!(r.check_joint_vector(&THETA0).is_ok());
    assert!(matches!(
        r.check_joint_vector(&[0.0; 6]),
        Err(RobotError::JointCount {
            expected: 7,
            got: 6
        })
    ));
    let mut q = THETA0;
    q[2] = f64::NAN;
    assert!(
        r.check_joint_vector(&q)
            .unwrap_err()
            .to_string()
            .contains("'S3'")
    );
}

#[test]
fn a_prismatic_column_is_its_axis_and_a_revolute_one_is_axis_cross_lever() {
    let r = load(
        &two_link(
            "prismatic",
            r#"<limit lower="0" upper="0.5" velocity="2" effort="3"/>"#,
        ),
        None,
        None,
    )
    .unwrap();
    // j1 turns about z by 0.3; j2 slides 0.25 along the turned y at height 1:
    // the tip is at (−0.25 sin 0.3, 0.25 cos 0.3, 1).
    let (s, c) = (0.3_f64.sin(), 0.3_f64.cos());
    let q = [0.3, 0.25];
    let f = r.forward(&q);
    assert_eq!(f.rotary, vec![true, false]);
    let tip = f.link_origin(r.tip());
    assert_near(tip, [-0.25 * s, 0.25 * c, 1.0], 1e-12, "tip");
    let j = f.point_jacobian(r.tip(), &tip);
    // z × tip for j1, the turned y axis for j2.
    let want = [[-0.25 * c, -0.25 * s, 0.0], [-s, c, 0.0]];
    for (k, w) in want.iter().enumerate() {
        let err = (j.column(k) - Vector3::from(*w)).norm();
        assert!(err < 1e-12, "column {k}: {:?} vs {w:?}", j.column(k));
    }
    // The middle link b is moved by j1 only.
    let jb = f.point_jacobian(1, &Point3::new(1.0, 0.0, 0.0));
    assert!((jb.column(0) - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
    assert_eq!(jb.column(1).norm(), 0.0);
}

/// The two-link chain with a prismatic j2 and mass properties on b and c.
fn slider(inertial_b: &str, inertial_c: &str) -> Robot {
    let text = two_link(
        "prismatic",
        r#"<limit lower="0" upper="0.5" velocity="2" effort="3"/>"#,
    )
    .replace(
        r#"<link name="b"/>"#,
        &format!(r#"<link name="b">{inertial_b}</link>"#),
    )
    .replace(
        r#"<link name="c"/>"#,
        &format!(r#"<link name="c">{inertial_c}</link>"#),
    );
    load(&text, None, None).unwrap()
}

#[test]
fn the_inertia_of_a_slider_on_a_turntable() {
    // c: 3 kg at its origin, Izz = 0.3. At q = (0.3, 0.25) it sits 0.25 m off the
    // turntable's axis: M₀₀ = 3·0.25² + 0.3, M₁₁ = 3 (a slide moves mass, turns no
    // inertia), M₀₁ = 3 (z × p)·ŷ' = 0 (the slide is radial).
    let c = r#"<inertial><mass value="3"/>
        <inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    // b: massless, so its tensor is unused, however large.
    let b = r#"<inertial><mass value="0"/>
        <inertia ixx="5" iyy="5" izz="5" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let r = slider(b, c);
    let m = r.mass_matrix(&[0.3, 0.25]);
    let want = [[3.0 * 0.0625 + 0.3, 0.0], [0.0, 3.0]];
    for i in 0..2 {
        for j in 0..2 {
            assert!((m[(i, j)] - want[i][j]).abs() < 1e-12, "M = {m}");
        }
    }
    // Half the effort (1 for j1, 3 for j2) over the diagonal inertia.
    let a = r.deliverable_acceleration(&[0.3, 0.25]);
    assert!((a[0] - 0.5 / 0.4875).abs() < 1e-12, "{a:?}");
    assert!((a[1] - 0.5).abs() < 1e-12, "{a:?}");
    // No mass anywhere: nothing to accelerate, no bound.
    let massless = r#"<inertial><mass value="0"/>
        <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let free = slider(massless, massless);
    assert_eq!(
        free.mass_matrix(&[0.3, 0.25]),
        nalgebra::DMatrix::zeros(2, 2)
    );
    assert_eq!(
        free.deliverable_acceleration(&[0.3, 0.25]),
        vec![f64::INFINITY; 2]
    );
}

#[test]
fn a_tumbling_link_feels_its_rotated_inertia() {
    // j1 about z, then a revolute j2 about y at height 1 with a 2 kg body on its axis,
    // inertia diag(0.1, 0.2, 0.25). Turning j2 by φ tilts the body: about the world z
    // axis it has Ixx sin²φ + Izz cos²φ (body x tilts into world z); about j2 its Iyy.
    let text = two_link(
        "revolute",
        r#"<limit lower="-3" upper="3" velocity="2" effort="3"/>"#,
    )
    .replace(
        r#"<link name="c"/>"#,
        r#"<link name="c"><inertial><mass value="2"/>
        <inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0" ixz="0" iyz="0"/></inertial></link>"#,
    );
    let r = load(&text, None, None).unwrap();
    for phi in [0.0, 0.4, 1.2] {
        let m = r.mass_matrix(&[0.7, phi]);
        let (s, c) = (f64::sin(phi), f64::cos(phi));
        let m00 = 0.1 * s * s + 0.25 * c * c;
        assert!((m[(0, 0)] - m00).abs() < 1e-12, "φ {phi}: M = {m}");
        assert!((m[(1, 1)] - 0.2).abs() < 1e-12, "φ {phi}: M = {m}");
        assert!(m[(0, 1)].abs() < 1e-12 && m[(1, 0)].abs() < 1e-12, "{m}");
    }
}

/// j1 about z, j2 about y at height 1, the tip c: 2 kg at (0.5, 0, 0), diag(0.01, 0.02,
/// 0.03); `CARRIED` is replaced by what hangs off c.
const CARRIER: &str = r#"<robot name="t">
  <link name="a"/><link name="b"/>
  <link name="c">INERTIAL</link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0 1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  CARRIED
</robot>"#;

const C_OWN: &str = r#"<inertial><origin xyz="0.5 0 0"/><mass value="2"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>"#;

#[test]
fn links_hanging_off_the_chain_add_their_mass_to_the_link_they_hang_from() {
    // Off c: a plate on a fixed joint at (1, 0, 0) turned +π/2 about z, 1 kg at (0.2, 0, 0)
    // of its frame with diag(0.04, 0.05, 0.06), and a box collision shape; off the plate a
    // slide on a prismatic joint along the plate's x, limits [0.1, 0.3] so held at 0.1,
    // 1 kg at its origin with diag(0.01, 0.01, 0.01).
    let carried = r#"
      <link name="plate">
        <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
          <inertia ixx="0.04" iyy="0.05" izz="0.06" ixy="0" ixz="0" iyz="0"/></inertial>
        <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
      </link>
      <link name="slide"><inertial><mass value="1"/>
          <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="c_plate" type="fixed"><parent link="c"/><child link="plate"/>
        <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
      <joint name="plate_slide" type="prismatic"><parent link="plate"/><child link="slide"/>
        <axis xyz="1 0 0"/><limit lower="0.1" upper="0.3" velocity="1" effort="1"/></joint>"#;
    let tree = CARRIER
        .replace("INERTIAL", C_OWN)
        .replace("CARRIED", carried);
    let tree = load(&tree, None, Some("c")).unwrap();
    // By hand, in c's frame: the plate's centre at (1, 0.2, 0) with diag(0.05, 0.04, 0.06)
    // (x and y swap under the quarter turn), the slide's at (1, 0.1, 0). Together 4 kg,
    // centre ((2·0.5 + 1 + 1)/4, (0.2 + 0.1)/4, 0) = (0.75, 0.075, 0). Offsets from it
    // (−0.25, −0.075), (0.25, 0.125), (0.25, 0.025) with masses 2, 1, 1 add
    // Σm·dy² = 0.0275 to ixx, Σm·dx² = 0.25 to iyy, both to izz, −Σm·dx·dy = −0.075 to ixy,
    // on top of the tensors' sum diag(0.07, 0.07, 0.10).
    let merged = CARRIER
        .replace(
            "INERTIAL",
            r#"<inertial><origin xyz="0.75 0.075 0"/><mass value="4"/>
            <inertia ixx="0.0975" iyy="0.32" izz="0.3775" ixy="-0.075" ixz="0" iyz="0"/>
            </inertial>"#,
        )
        .replace("CARRIED", "");
    let merged = load(&merged, None, None).unwrap();
    let alone = load(
        &CARRIER.replace("INERTIAL", C_OWN).replace("CARRIED", ""),
        None,
        None,
    )
    .unwrap();
    let c = &tree.links[2];
    assert_eq!(c.carried, ["plate", "slide"]);
    assert!(
        c.shapes.is_empty(),
        "the plate's box is not c's: {:?}",
        c.shapes
    );
    assert!((c.inertial.mass - 4.0).abs() < 1e-12);
    assert!((c.inertial.com - Point3::new(0.75, 0.075, 0.0)).norm() < 1e-12);
    let want = nalgebra::Matrix3::new(0.0975, -0.075, 0.0, -0.075, 0.32, 0.0, 0.0, 0.0, 0.3775);
    assert!(
        (c.inertial.inertia - want).amax() < 1e-12,
        "{}",
        c.inertial.inertia
    );
    for q in [[0.0, 0.0], [0.7, -0.4], [-2.1, 1.3], [2.9, 2.5]] {
        let (m, w) = (tree.mass_matrix(&q), merged.mass_matrix(&q));
        assert!((&m - &w).amax() < 1e-12, "q {q:?}: {m} vs {w}");
        // and the carried links do count: without them M is another matrix
        assert!((&m - alone.mass_matrix(&q)).amax() > 0.1, "q {q:?}");
    }
}

#[test]
fn joints_off_the_chain_are_held_at_zero_clamped_into_their_limits() {
    // One joint about x, the tip a massless; everything else hangs off a:
    // - flap: revolute about z with limits [π/2, 3], held at π/2; 1 kg at (0.3, 0, 0) of its
    //   frame with diag(0.01, 0.02, 0.03), so at (0, 0.3, 0) of a's with diag(0.02, 0.01,
    //   0.03): 0.02 + 1·0.3² = 0.11 about x;
    // - tab: prismatic along z with limits [−0.5, −0.2], held at −0.2; 2 kg at its origin with
    //   0.001 about every axis: 0.001 + 2·0.2² = 0.081;
    // - wheel: continuous at (0, 0.1, 0), held at its origin; 1 kg, 0.001: 0.001 + 0.1² = 0.011.
    let text = r#"<robot name="t">
      <link name="base"/><link name="a"/>
      <link name="flap"><inertial><origin xyz="0.3 0 0"/><mass value="1"/>
        <inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="tab"><inertial><mass value="2"/>
        <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="wheel"><inertial><mass value="1"/>
        <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="1 0 0"/>
        <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
      <joint name="flap" type="revolute"><parent link="a"/><child link="flap"/>
        <axis xyz="0 0 1"/><limit lower="1.5707963267948966" upper="3" velocity="1" effort="1"/></joint>
      <joint name="tab" type="prismatic"><parent link="a"/><child link="tab"/>
        <axis xyz="0 0 1"/><limit lower="-0.5" upper="-0.2" velocity="1" effort="1"/></joint>
      <joint name="wheel" type="continuous"><parent link="a"/><child link="wheel"/>
        <origin xyz="0 0.1 0"/><axis xyz="1 0 0"/><limit velocity="1" effort="1"/></joint>
    </robot>"#;
    let r = load(text, None, Some("a")).unwrap();
    assert_eq!(r.links[1].carried, ["flap", "tab", "wheel"]);
    for q in [0.0, 1.1, -2.5] {
        let m = r.mass_matrix(&[q])[(0, 0)];
        assert!((m - (0.11 + 0.081 + 0.011)).abs() < 1e-12, "q {q}: M = {m}");
    }
}
