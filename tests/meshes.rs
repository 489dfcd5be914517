//! Mesh collision geometry: STL (binary, ASCII) and OBJ files written here, `scale` and
//! `<origin>`, every way a path resolves (package_paths, ROS_PACKAGE_PATH, the URDF's own
//! package, file://, relative), the errors, hulls against the primitives they approximate,
//! and the convex decomposition.

use clearance::control::FAR;
use clearance::physics::{convexify_meshes, link_radius, link_shape, obstacle_shape, proximity};
use clearance::robot::{Geometry, PackagePaths, Robot, RobotError, UrdfOptions};
use clearance::{ObstacleShape, World};
use nalgebra::{Isometry3, Point3, Vector3};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The 12 triangles of the axis-aligned box [lo, hi], outward counter-clockwise.
fn box_triangles(lo: [f32; 3], hi: [f32; 3]) -> Vec<[[f32; 3]; 3]> {
    let c = |i: usize| {
        [
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]
    };
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    quads
        .iter()
        .flat_map(|q| [[c(q[0]), c(q[1]), c(q[2])], [c(q[0]), c(q[2]), c(q[3])]])
        .collect()
}

fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        b.extend([0u8; 12]); // normal: readers recompute it
        for v in t {
            for c in v {
                b.extend(c.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

fn ascii_stl(triangles: &[[[f32; 3]; 3]]) -> String {
    let mut s = String::from("solid test\n");
    for t in triangles {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for v in t {
            s.push_str(&format!("      vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid test\n");
    s
}

/// A cube of side 1 about the origin as OBJ, with a material library that does not exist.
fn obj_cube() -> String {
    let mut s = String::from("mtllib missing.mtl\no cube\n");
    for i in 0..8 {
        let f = |bit: usize| if i & bit == 0 { -0.5 } else { 0.5 };
        s.push_str(&format!("v {} {} {}\n", f(1), f(2), f(4)));
    }
    for q in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        s.push_str(&format!("f {} {} {} {}\n", q[0], q[1], q[2], q[3]));
    }
    s
}

/// The regular-ish tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1).
fn tetrahedron() -> Vec<[[f32; 3]; 3]> {
    let p = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    vec![
        [p[0], p[2], p[1]],
        [p[0], p[1], p[3]],
        [p[0], p[3], p[2]],
        [p[1], p[2], p[3]],
    ]
}

/// A one-joint URDF whose link `arm` collides as the mesh `filename`.
fn urdf(filename: &str, extra: &str) -> String {
    format!(
        r#"<robot name="m">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision>{extra}<geometry><mesh filename="{filename}"/></geometry></collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="10"/>
  </joint>
</robot>"#
    )
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

fn load(urdf_path: &Path, packages: PackagePaths) -> Result<Robot, RobotError> {
    Robot::from_urdf_file_with(
        urdf_path,
        &UrdfOptions {
            base: None,
            tip: None,
            packages,
        },
    )
}

/// The mesh vertices of link `arm` (link 1), as loaded.
fn vertices(r: &Robot) -> Vec<Point3<f64>> {
    match &r.links[1].shapes[0].geometry {
        Geometry::Mesh { vertices, .. } => vertices.to_vec(),
        g => panic!("not a mesh: {g:?}"),
    }
}

fn extent(v: &[Point3<f64>]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in v {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

fn near(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= tol)
}

#[test]
fn binary_stl_loads_scaled_and_placed_in_the_link_frame() {
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir.path().join("cube.stl"),
        binary_stl(&box_triangles([-0.5; 3], [0.5; 3])),
    );
    let text = urdf("cube.stl", r#"<origin xyz="1 2 3"/>"#).replace(
        r#"filename="cube.stl""#,
        r#"filename="cube.stl" scale="0.1 0.2 0.3""#,
    );
    let file = dir.path().join("r.urdf");
    write(&file, text);
    let r = load(&file, PackagePaths::only(vec![])).unwrap();
    let s = &r.links[1].shapes[0];
    assert_eq!(s.origin, Isometry3::identity(), "vertices carry the origin");
    let (lo, hi) = extent(&vertices(&r));
    assert!(near(lo, [0.95, 1.9, 2.85], 1e-7), "{lo:?}");
    assert!(near(hi, [1.05, 2.1, 3.15], 1e-7), "{hi:?}");
}

#[test]
fn ascii_stl_and_obj_load() {
    let dir = tempfile::tempdir().unwrap();
    write(&dir.path().join("tet.stl"), ascii_stl(&tetrahedron()));
    write(&dir.path().join("cube.obj"), obj_cube());
    let file = dir.path().join("tet.urdf");
    write(&file, urdf("tet.stl", ""));
    let r = load(&file, PackagePaths::only(vec![])).unwrap();
    let v = vertices(&r);
    for corner in [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ] {
        assert!(
            v.iter().any(|p| near([p.x, p.y, p.z], corner, 1e-7)),
            "corner {corner:?} missing from {v:?}"
        );
    }
    let file = dir.path().join("cube.urdf");
    write(
        &file,
        urdf("cube.obj", "").replace(
            r#"filename="cube.obj""#,
            r#"filename="cube.obj" scale="2 2 2""#,
        ),
    );
    let r = load(&file, PackagePaths::only(vec![])).unwrap();
    let (lo, hi) = extent(&vertices(&r));
    assert!(
        near(lo, [-1.0; 3], 1e-7) && near(hi, [1.0; 3], 1e-7),
        "{lo:?} {hi:?}"
    );
    // quads became triangles: 6 faces, 12 triangles
    match &r.links[1].shapes[0].geometry {
        Geometry::Mesh { triangles, .. } => assert_eq!(triangles.len(), 12),
        g => panic!("{g:?}"),
    }
}

/// tmp/pkgs/mypkg/meshes/cube.stl and a URDF in tmp/desc/ naming it as a package URL.
fn package_layout(dir: &Path) -> PathBuf {
    write(
        &dir.join("pkgs/mypkg/meshes/cube.stl"),
        binary_stl(&box_triangles([-0.5; 3], [0.5; 3])),
    );
    let file = dir.join("desc/r.urdf");
    write(&file, urdf("package://mypkg/meshes/cube.stl", ""));
    file
}

#[test]
fn package_urls_resolve_through_package_paths_then_ros_package_path() {
    let dir = tempfile::tempdir().unwrap();
    let file = package_layout(dir.path());
    let pkgs = dir.path().join("pkgs");
    // package_paths: a folder holding the package, or the package folder itself
    assert!(load(&file, PackagePaths::only(vec![pkgs.clone()])).is_ok());
    assert!(load(&file, PackagePaths::only(vec![pkgs.join("mypkg")])).is_ok());
    // ROS_PACKAGE_PATH: colon separated, searched after package_paths
    let ros = PackagePaths {
        folders: vec![dir.path().join("desc")],
        ros_package_path: Some(format!("/nonexistent:{}", pkgs.display()).into()),
    };
    assert!(load(&file, ros).is_ok());
    // nowhere: the error names the URDF, the link, the URL and where it looked
    let e = load(&file, PackagePaths::only(vec![dir.path().join("desc")])).unwrap_err();
    assert!(matches!(e, RobotError::MeshNotFound { .. }), "{e:?}");
    let msg = e.to_string();
    for part in [
        file.display().to_string(),
        "link 'arm'".into(),
        "package://mypkg/meshes/cube.stl".into(),
        dir.path()
            .join("desc/mypkg/meshes/cube.stl")
            .display()
            .to_string(),
        "ROS_PACKAGE_PATH is not set".into(),
    ] {
        assert!(msg.contains(&part), "{part} not in: {msg}");
    }
}

#[test]
fn a_package_that_holds_its_urdf_resolves_by_its_folder_name() {
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir.path().join("mypkg/meshes/cube.stl"),
        binary_stl(&box_triangles([-0.5; 3], [0.5; 3])),
    );
    let file = dir.path().join("mypkg/urdf/r.urdf");
    write(&file, urdf("package://mypkg/meshes/cube.stl", ""));
    assert!(load(&file, PackagePaths::only(vec![])).is_ok());
    // a URL leaving its package is refused
    write(&file, urdf("package://mypkg/../mypkg/meshes/cube.stl", ""));
    let e = load(&file, PackagePaths::only(vec![]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("relative PATH inside the package"), "{e}");
}

#[test]
fn the_ros_package_path_of_the_environment_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let file = package_layout(dir.path());
    let run = |ros: Option<&Path>| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_clearance"));
        c.arg("robot").arg(&file);
        match ros {
            Some(p) => c.env("ROS_PACKAGE_PATH", p),
            None => c.env_remove("ROS_PACKAGE_PATH"),
        };
        c.output().unwrap()
    };
    let ok = run(Some(&dir.path().join("pkgs")));
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("1 collision mesh ("));
    let no = run(None);
    assert!(!no.status.success());
    assert!(
        String::from_utf8_lossy(&no.stderr).contains("not found"),
        "{}",
        String::from_utf8_lossy(&no.stderr)
    );
}

#[test]
fn file_urls_and_relative_paths_start_at_the_urdf_folder() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("desc/meshes/cube.stl");
    write(&mesh, binary_stl(&box_triangles([-0.5; 3], [0.5; 3])));
    let file = dir.path().join("desc/r.urdf");
    for name in [
        "meshes/cube.stl".to_string(),
        "file://meshes/cube.stl".into(),
        format!("file://{}", mesh.display()),
        mesh.display().to_string(),
    ] {
        write(&file, urdf(&name, ""));
        // loaded from elsewhere: relative paths follow the URDF, not the working folder
        load(&file, PackagePaths::only(vec![])).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    write(&file, urdf("cube.stl", ""));
    let e = load(&file, PackagePaths::only(vec![]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&dir.path().join("desc/cube.stl").display().to_string()),
        "{e}"
    );
}

#[test]
fn unreadable_and_flat_meshes_are_refused_with_their_path() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("r.urdf");
    let cases: [(&str, Vec<u8>, &str); 4] = [
        (
            "junk.stl",
            b"this is not a mesh".to_vec(),
            "not a valid STL file",
        ),
        (
            "shape.ply",
            b"ply\nformat ascii 1.0\n".to_vec(),
            "not a mesh",
        ),
        (
            "flat.stl",
            binary_stl(&[[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]),
            "spans no volume",
        ),
        ("empty.stl", binary_stl(&[]), "no triangles"),
    ];
    for (name, bytes, why) in cases {
        let mesh = dir.path().join(name);
        write(&mesh, bytes);
        write(&file, urdf(name, ""));
        let e = load(&file, PackagePaths::only(vec![])).unwrap_err();
        assert!(matches!(e, RobotError::MeshRead { .. }), "{name}: {e:?}");
        let msg = e.to_string();
        for part in [
            file.display().to_string(),
            "link 'arm'".into(),
            mesh.display().to_string(),
            why.into(),
        ] {
            assert!(msg.contains(&part), "{name}: {part} not in: {msg}");
        }
    }
    // a folder where the mesh should be
    std::fs::create_dir_all(dir.path().join("dir.stl")).unwrap();
    write(&file, urdf("dir.stl", ""));
    let msg = load(&file, PackagePaths::only(vec![]))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("not a regular file"), "{msg}");
    // a zero scale flattens any mesh
    write(
        &dir.path().join("cube.stl"),
        binary_stl(&box_triangles([-0.5; 3], [0.5; 3])),
    );
    write(
        &file,
        urdf("cube.stl", "").replace(
            r#"filename="cube.stl""#,
            r#"filename="cube.stl" scale="1 0 1""#,
        ),
    );
    let msg = load(&file, PackagePaths::only(vec![]))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("link 'arm'") && msg.contains("scale"), "{msg}");
}

#[test]
fn world_package_paths_are_relative_to_the_world_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = package_layout(dir.path());
    let world = |paths: &str| {
        format!(
            "name = \"w\"\n[robot]\nurdf = \"desc/r.urdf\"\npackage_paths = {paths}\ninitial_joints = [0.0]\n[task]\ntype = \"hold\"\nduration = 0.1\n"
        )
    };
    let wfile = dir.path().join("w.toml");
    let w = World::from_str_with(&world("[\"pkgs\"]"), &wfile, &[]).unwrap();
    assert!(matches!(
        w.robot.links[1].shapes[0].geometry,
        Geometry::Mesh { .. }
    ));
    let e = World::from_str_with(&world("[\"nope\"]"), &wfile, &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope") && e.contains("not a folder"), "{e}");
    let _ = file;
}

/// A UV sphere of `radius` with `rings` × 2·`rings` quads, as vertices and triangles.
fn uv_sphere(radius: f64, rings: usize) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let seg = 2 * rings;
    let mut v = vec![Point3::new(0.0, 0.0, radius)];
    for i in 1..rings {
        let th = PI * i as f64 / rings as f64;
        for j in 0..seg {
            let ph = 2.0 * PI * j as f64 / seg as f64;
            v.push(Point3::new(
                radius * th.sin() * ph.cos(),
                radius * th.sin() * ph.sin(),
                radius * th.cos(),
            ));
        }
    }
    v.push(Point3::new(0.0, 0.0, -radius));
    // the hull needs no triangles; give it a fan so the mesh is well formed
    let t = (1..v.len() as u32 - 1).map(|k| [0, k, k + 1]).collect();
    (v, t)
}

fn mesh(v: Vec<Point3<f64>>, t: Vec<[u32; 3]>) -> Geometry {
    Geometry::Mesh {
        vertices: v.into(),
        triangles: t.into(),
        source: "test".into(),
    }
}

#[test]
fn hulls_measure_like_the_primitives_they_approximate() {
    let probe = obstacle_shape(&ObstacleShape::Ball { radius: 0.02 });
    let points = [
        [0.3, 0.0, 0.0],
        [0.1, 0.2, -0.15],
        [-0.05, -0.05, 0.25],
        [0.12, 0.0, 0.0],
        [0.11, 0.0, 0.0], // the probe's centre outside, 1 cm of it inside: depth agrees
    ];
    // sphere r 0.1, 32 rings: the hull lies within r (1 - cos(π/32)) = 0.48 mm of it
    let (v, t) = uv_sphere(0.1, 32);
    let (hull, fix) = link_shape(&mesh(v.clone(), t.clone()));
    let (ball, _) = link_shape(&Geometry::Sphere { radius: 0.1 });
    let tess = 0.1 * (1.0 - (PI / 32.0).cos());
    for p in points {
        let at = Isometry3::translation(p[0], p[1], p[2]);
        let d_hull = proximity(&fix, &hull, &at, &probe, FAR).unwrap().distance;
        let d_ball = proximity(&Isometry3::identity(), &ball, &at, &probe, FAR)
            .unwrap()
            .distance;
        assert!(
            d_hull >= d_ball - 1e-9 && d_hull <= d_ball + tess + 1e-9,
            "at {p:?}: hull {d_hull}, ball {d_ball}"
        );
    }
    // with the probe's centre inside the hull, parry's depth is approximate (EPA): only
    // its sign is asserted (the ball's centre at the sphere's: −0.108 m against −0.12 m)
    for p in [[0.0, 0.0, 0.0], [0.0, 0.095, 0.0]] {
        let at = Isometry3::translation(p[0], p[1], p[2]);
        let d_hull = proximity(&fix, &hull, &at, &probe, FAR).unwrap().distance;
        assert!(d_hull < -0.015, "at {p:?}: hull {d_hull}");
    }
    let r = link_radius(&mesh(v, t));
    assert!(r <= 0.1 && r >= 0.1 - tess, "sphere hull radius {r}");
    // box 0.1 × 0.2 × 0.3 half extents, its faces tessellated with extra points: exact
    let half = Vector3::new(0.1, 0.2, 0.3);
    let mut v = Vec::new();
    for i in 0..=4 {
        for j in 0..=4 {
            for k in 0..=4 {
                let f = |n: usize| n as f64 / 2.0 - 1.0;
                v.push(Point3::new(half.x * f(i), half.y * f(j), half.z * f(k)));
            }
        }
    }
    let t = vec![[0, 1, 2]];
    let (hull, fix) = link_shape(&mesh(v.clone(), t.clone()));
    let (cuboid, _) = link_shape(&Geometry::Box { half_extents: half });
    for p in points {
        let at = Isometry3::translation(p[0], p[1], p[2]);
        let d_hull = proximity(&fix, &hull, &at, &probe, FAR).unwrap().distance;
        let d_box = proximity(&Isometry3::identity(), &cuboid, &at, &probe, FAR)
            .unwrap()
            .distance;
        assert!(
            (d_hull - d_box).abs() < 1e-9,
            "at {p:?}: hull {d_hull}, box {d_box}"
        );
    }
    assert!((link_radius(&mesh(v, t)) - 0.1).abs() < 1e-9);
}

#[test]
fn convexify_keeps_the_hull_and_decomposition_splits_two_cubes() {
    let dir = tempfile::tempdir().unwrap();
    // two unit-ish cubes 0.2 m apart in one file
    let mut tris = box_triangles([-0.3, -0.1, -0.1], [-0.1, 0.1, 0.1]);
    tris.extend(box_triangles([0.1, -0.1, -0.1], [0.3, 0.1, 0.1]));
    write(&dir.path().join("two.stl"), binary_stl(&tris));
    let file = dir.path().join("r.urdf");
    write(&file, urdf("two.stl", ""));
    let raw = load(&file, PackagePaths::only(vec![])).unwrap();
    let gap = Isometry3::translation(0.0, 0.0, 0.0);
    let probe = obstacle_shape(&ObstacleShape::Ball { radius: 0.01 });
    let depth = |r: &Robot| {
        r.links[1]
            .shapes
            .iter()
            .map(|s| {
                let (sh, fix) = link_shape(&s.geometry);
                proximity(&(s.origin * fix), &sh, &gap, &probe, FAR)
                    .unwrap()
                    .distance
            })
            .fold(FAR, f64::min)
    };
    let mut hull = raw.clone();
    convexify_meshes(&mut hull, false);
    assert_eq!(hull.links[1].shapes.len(), 1);
    // the hull spans the gap: the probe at its middle is inside, 0.1 m + 0.01 m deep
    assert!((depth(&raw) + 0.11).abs() < 1e-6, "{}", depth(&raw));
    assert!((depth(&hull) - depth(&raw)).abs() < 1e-9);
    let mut parts = raw.clone();
    convexify_meshes(&mut parts, true);
    assert!(
        parts.links[1].shapes.len() >= 2,
        "{:?}",
        parts.links[1].shapes.len()
    );
    // the parts leave the gap free: 0.1 m to each cube, less the probe's 0.01 m
    let d = depth(&parts);
    assert!((d - 0.09).abs() < 0.01, "gap clearance {d}");
}
