//! The bundled real arms: forward kinematics against numbers computed without the loader
//! (the Panda's published modified DH parameters; the iiwa's joint origins chained by hand,
//! and the law of cosines across its elbow), the Panda's mass matrix against Pinocchio's on
//! its full URDF tree, their worlds' mesh hulls, and playback.

use clearance::physics::SceneShapes;
use clearance::robot::{Geometry, Robot};
use clearance::run::Playback;
use clearance::world::World;
use nalgebra::{Isometry3, Matrix3, Matrix4, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn rot_x(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(
        1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}
fn rot_y(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(
        c, 0.0, s, 0.0, 0.0, 1.0, 0.0, 0.0, -s, 0.0, c, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}
fn rot_z(a: f64) -> Matrix4<f64> {
    let (s, c) = a.sin_cos();
    Matrix4::new(
        c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}
fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m[(0, 3)] = x;
    m[(1, 3)] = y;
    m[(2, 3)] = z;
    m
}

/// Position and rotation of an isometry and of a 4×4 transform agree to `tol`.
fn assert_same(got: &Isometry3<f64>, want: &Matrix4<f64>, tol: f64, what: &str) {
    let p = got.translation.vector;
    let wp = Vector3::new(want[(0, 3)], want[(1, 3)], want[(2, 3)]);
    let r: Matrix3<f64> = *got.rotation.to_rotation_matrix().matrix();
    let wr: Matrix3<f64> = want.fixed_view::<3, 3>(0, 0).into();
    assert!(
        (p - wp).norm() < tol && (r - wr).amax() < tol,
        "{what}: got {p:?} / {r:?}, want {wp:?} / {wr:?}"
    );
}

fn panda() -> Robot {
    Robot::from_urdf_file(
        root("robots/panda/panda.urdf"),
        Some("panda_link0"),
        Some("panda_hand_tcp"),
    )
    .unwrap()
}

/// Franka's published modified (Craig) DH parameters: (a, d, α) per joint, then the flange.
const PANDA_DH: [(f64, f64, f64); 7] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -FRAC_PI_2),
    (0.0, 0.316, FRAC_PI_2),
    (0.0825, 0.0, FRAC_PI_2),
    (-0.0825, 0.384, -FRAC_PI_2),
    (0.0, 0.0, FRAC_PI_2),
    (0.088, 0.0, FRAC_PI_2),
];

#[test]
fn panda_forward_kinematics_matches_its_published_dh_parameters() {
    let r = panda();
    assert_eq!(r.dof(), 7);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let ready = [
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        FRAC_PI_2,
        FRAC_PI_4,
    ];
    let mut configs = vec![[0.0; 7], ready];
    for _ in 0..5 {
        let mut q = [0.0; 7];
        for (k, l) in r.limits().iter().enumerate() {
            q[k] = rng.random_range(l.lower..l.upper);
        }
        configs.push(q);
    }
    for q in configs {
        let f = r.forward(&q);
        let mut t = Matrix4::identity();
        for (k, &(a, d, alpha)) in PANDA_DH.iter().enumerate() {
            t = t * rot_x(alpha) * trans(a, 0.0, 0.0) * rot_z(q[k]) * trans(0.0, 0.0, d);
            let link = r.link_index(&format!("panda_link{}", k + 1)).unwrap();
            assert_same(&f.links[link], &t, 1e-9, &format!("link{} at {q:?}", k + 1));
        }
        let flange = t * trans(0.0, 0.0, 0.107);
        let link8 = r.link_index("panda_link8").unwrap();
        assert_same(&f.links[link8], &flange, 1e-9, &format!("flange at {q:?}"));
        // the hand is turned −π/4 about the flange's z; its TCP is 0.1034 m along z
        let tcp = flange * rot_z(-FRAC_PI_4) * trans(0.0, 0.0, 0.1034);
        assert_same(&f.links[r.tip()], &tcp, 1e-9, &format!("TCP at {q:?}"));
    }
    // the ready pose's flange, as Franka documents it: (0.307, 0, 0.590), pointing down
    let f = r.forward(&ready);
    let p = f.link_origin(r.link_index("panda_link8").unwrap());
    assert!(
        (p - nalgebra::Point3::new(0.307, 0.0, 0.5903)).norm() < 1e-3,
        "{p:?}"
    );
}

/// Pinocchio's joint-space inertia of the Panda on its full URDF tree (fingers held at 0):
/// (q, M) pairs from `tests/fixtures/panda_mass_matrix.txt`, whose header says how they
/// were computed (`scripts/panda_crba.py`).
fn pinocchio_panda() -> Vec<([f64; 7], [[f64; 7]; 7])> {
    let text = std::fs::read_to_string(root("tests/fixtures/panda_mass_matrix.txt")).unwrap();
    let mut out: Vec<([f64; 7], [[f64; 7]; 7])> = Vec::new();
    let mut rows = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut words = line.split_whitespace();
        let tag = words.next().unwrap();
        let v: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
        let v: [f64; 7] = v.try_into().unwrap();
        match tag {
            "q" => {
                assert!(out.is_empty() || rows == 7, "a short M before {line}");
                out.push((v, [[0.0; 7]; 7]));
                rows = 0;
            }
            "M" => {
                out.last_mut().unwrap().1[rows] = v;
                rows += 1;
            }
            _ => panic!("unknown line {line}"),
        }
    }
    assert_eq!(rows, 7);
    out
}

#[test]
fn panda_mass_matrix_matches_pinocchio_on_the_full_tree() {
    let r = panda();
    // the fingers hang off the hand, on prismatic joints outside the chain
    let hand = &r.links[r.link_index("panda_hand").unwrap()];
    assert_eq!(hand.carried, ["panda_leftfinger", "panda_rightfinger"]);
    assert!((hand.inertial.mass - (0.73 + 2.0 * 0.015)).abs() < 1e-12);
    let cases = pinocchio_panda();
    assert_eq!(cases.len(), 5);
    for (q, want) in cases {
        let m = r.mass_matrix(&q);
        for (i, row) in want.iter().enumerate() {
            for (j, w) in row.iter().enumerate() {
                assert!(
                    (m[(i, j)] - w).abs() < 1e-9,
                    "q {q:?}: M[{i}][{j}] = {} against Pinocchio's {w}",
                    m[(i, j)]
                );
            }
        }
    }
}

fn iiwa() -> Robot {
    Robot::from_urdf_file(root("robots/iiwa14/iiwa14.urdf"), None, None).unwrap()
}

/// The iiwa's joint origins (xyz, rpy) as its URDF writes them; every axis is z.
const IIWA_JOINTS: [([f64; 3], [f64; 3]); 7] = [
    ([0.0, 0.0, 0.1575], [0.0, 0.0, 0.0]),
    ([0.0, 0.0, 0.2025], [FRAC_PI_2, 0.0, PI]),
    ([0.0, 0.2045, 0.0], [FRAC_PI_2, 0.0, PI]),
    ([0.0, 0.0, 0.2155], [FRAC_PI_2, 0.0, 0.0]),
    ([0.0, 0.1845, 0.0], [-FRAC_PI_2, PI, 0.0]),
    ([0.0, 0.0, 0.2155], [FRAC_PI_2, 0.0, 0.0]),
    ([0.0, 0.081, 0.0], [-FRAC_PI_2, PI, 0.0]),
];

#[test]
fn iiwa_forward_kinematics_matches_its_joint_origins_and_its_elbow_triangle() {
    let r = iiwa();
    assert_eq!(r.dof(), 7);
    assert_eq!(r.links.last().unwrap().name, "lbr_iiwa_link_7");
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut configs = vec![[0.0; 7], [0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0]];
    for _ in 0..5 {
        let mut q = [0.0; 7];
        for (k, l) in r.limits().iter().enumerate() {
            q[k] = rng.random_range(l.lower..l.upper);
        }
        configs.push(q);
    }
    for q in configs {
        let f = r.forward(&q);
        let mut t = Matrix4::identity();
        for (k, (xyz, rpy)) in IIWA_JOINTS.iter().enumerate() {
            // URDF rpy: fixed-axis roll, pitch, yaw = Rz(yaw) Ry(pitch) Rx(roll)
            t = t
                * trans(xyz[0], xyz[1], xyz[2])
                * rot_z(rpy[2])
                * rot_y(rpy[1])
                * rot_x(rpy[0])
                * rot_z(q[k]);
            assert_same(
                &f.links[k + 1],
                &t,
                1e-9,
                &format!("link_{} at {q:?}", k + 1),
            );
        }
        // convention-free: shoulder (joint 2) to elbow (joint 4) is 0.42 m, elbow to wrist
        // (joint 6) 0.40 m, and the shoulder–wrist distance follows the elbow angle q4
        let (s, e, w) = (f.link_origin(2), f.link_origin(4), f.link_origin(6));
        assert!(((e - s).norm() - 0.42).abs() < 1e-9);
        assert!(((w - e).norm() - 0.40).abs() < 1e-9);
        let want = (0.42f64.powi(2) + 0.40f64.powi(2) + 2.0 * 0.42 * 0.40 * q[3].cos()).sqrt();
        assert!(((w - s).norm() - want).abs() < 1e-9, "q4 = {}", q[3]);
    }
    // straight up at zero: joint 7's frame 1.261 m above the base
    let p = r.forward(&[0.0; 7]).link_origin(7);
    assert!(
        (p - nalgebra::Point3::new(0.0, 0.0, 1.261)).norm() < 1e-9,
        "{p:?}"
    );
}

#[test]
fn arm_worlds_collide_with_their_own_mesh_hulls() {
    for (name, links) in [("panda_crossing", 9), ("iiwa_crossing", 8)] {
        let w = World::load(root(&format!("worlds/{name}.toml"))).unwrap();
        let meshes: Vec<_> = w
            .robot
            .links
            .iter()
            .flat_map(|l| &l.shapes)
            .filter(|s| matches!(s.geometry, Geometry::Mesh { .. }))
            .collect();
        assert!(
            meshes.len() >= links
                && meshes.len() == w.robot.links.iter().map(|l| l.shapes.len()).sum::<usize>(),
            "{name}: {} mesh shapes",
            meshes.len()
        );
        // convexified at load: each mesh keeps only its hull's vertices
        for s in &meshes {
            if let Geometry::Mesh { vertices, .. } = &s.geometry {
                assert!(
                    (4..2000).contains(&vertices.len()),
                    "{name}: {}",
                    vertices.len()
                );
            }
        }
        let scene = SceneShapes::new(&w.robot, &w.obstacles);
        for placed in scene.links.iter().flatten() {
            assert!(placed.shape.as_convex_polyhedron().is_some());
            assert!(
                placed.radius > 0.005 && placed.radius < 0.1,
                "{}",
                placed.radius
            );
        }
        let p = Playback::new(&w, &scene);
        assert_eq!(p.links.len(), links, "{name}: links with shapes");
        for s in p.links.iter().flat_map(|l| &l.shapes) {
            assert_eq!(s.kind, "hull");
            assert!(s.vertices.len() >= 4 && s.triangles.len() >= 4);
            let n = s.vertices.len() as u32;
            assert!(s.triangles.iter().flatten().all(|&i| i < n));
        }
    }
}
