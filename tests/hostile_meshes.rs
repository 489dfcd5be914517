//! Issue 26, item 2: a 1 KB COLLADA mesh (a `<Name_array>` source) hung `check`, `run` and
//! `robot` forever; `count="4294967295"` made the loader allocate 17–96 GB, deep nesting
//! overflowed the stack, an 80 MB OBJ took 3.4 GB.
//!
//! Every file of `tests/data/hostile_meshes/` is read within bounds: refused with the
//! mesh file and the place in it named, or loaded — never a panic, an abort or a hang.
//! Generated cases cover what is too large to keep (30 000-deep nesting, a face of two
//! million corners, a file over the cap, a device, a FIFO); a property test mutates
//! valid STL, OBJ and COLLADA files (truncation, flipped bytes, huge counts).

mod common;

use clearance::robot::{
    MAX_MESH_BYTES, MAX_MESH_TRIANGLES, MAX_MESH_VERTICES, MAX_XML_DEPTH, MeshError, MeshPlace,
    Robot, RobotError,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/hostile_meshes");

/// The name the URDF is given; every message must start with it.
const URDF: &str = "hostile.urdf";

/// A one-joint arm whose link collides with the mesh at `mesh` (an absolute path).
fn urdf(mesh: &Path) -> String {
    format!(
        r#"<robot name="t"><link name="base"/>
  <link name="arm"><collision><geometry><mesh filename="{}"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>"#,
        mesh.display()
    )
}

/// Loads the arm with `mesh` on its own thread; fails the test if that takes over 60 s
/// (a hang fails instead of blocking the run; the bound is loose for a loaded machine —
/// these files take milliseconds) or panics.
fn load(mesh: &Path) -> Result<Robot, RobotError> {
    let text = urdf(mesh);
    let what = mesh.display().to_string();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let _ = tx.send(Robot::from_urdf_str(&text, URDF, None, None));
    });
    match rx.recv_timeout(Duration::from_secs(60)) {
        Ok(r) => r,
        Err(RecvTimeoutError::Timeout) => panic!("{what}: the loader did not return in 60 s"),
        Err(RecvTimeoutError::Disconnected) => panic!("{what}: the loader panicked"),
    }
}

/// The mesh problem of a refused load, after checking that its message names the URDF,
/// the link and the mesh file, and holds each of `parts`.
fn refused(mesh: &Path, parts: &[&str]) -> MeshError {
    let e = load(mesh).expect_err(&format!("{}: expected a refusal", mesh.display()));
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{URDF}: link 'arm'")), "{msg}");
    assert!(msg.contains(&mesh.display().to_string()), "{msg}");
    for p in parts {
        assert!(msg.contains(p), "{}: {p:?} not in: {msg}", mesh.display());
    }
    match e {
        RobotError::MeshRead { problem, .. } => *problem,
        other => panic!("{}: expected MeshRead, got {other:?}", mesh.display()),
    }
}

fn corpus(name: &str) -> PathBuf {
    Path::new(CORPUS).join(name)
}

/// Every corpus file and what it must give: `None` loads, else the message parts.
const CASES: &[(&str, Option<&[&str]>)] = &[
    ("valid_cube.dae", None),
    ("valid_cube.stl", None),
    ("valid_cube_ascii.stl", None),
    ("valid_cube.obj", None),
    // the file that hung mesh-loader: a Name_array beside the positions is valid COLLADA
    ("name_array_beside_positions.dae", None),
    (
        "name_array_as_positions.dae",
        Some(&["line 7", "<Name_array>", "<float_array>"]),
    ),
    (
        "float_array_count_4294967295.dae",
        Some(&["line 7", "count=\"4294967295\"", "holds 24 values"]),
    ),
    (
        "accessor_count_4294967295.dae",
        Some(&["line 7", "positions", "4294967295", "at most 3000000"]),
    ),
    (
        "accessor_offset_huge.dae",
        Some(&["line 7", "offset=\"18446744073709551615\""]),
    ),
    (
        "accessor_stride_huge.dae",
        Some(&["line 7", "stride=\"4294967295\"", "3 to 1024"]),
    ),
    (
        "input_offset_4294967295.dae",
        Some(&["line 9", "<input offset>", "at most 255"]),
    ),
    (
        "triangles_count_4294967295.dae",
        Some(&["line 9", "count=\"4294967295\"", "it has 36"]),
    ),
    (
        "polylist_count_4294967295.dae",
        Some(&["line 9", "count=\"4294967295\""]),
    ),
    (
        "vcount_4294967295.dae",
        Some(&["line 9", "<vcount>", "more than the 24 vertices"]),
    ),
    (
        "index_past_positions.dae",
        Some(&["line 9", "vertex index 4294967295", "hold 8"]),
    ),
    ("negative_index.dae", Some(&["line 9", "'-1'"])),
    (
        "node_instances_itself.dae",
        Some(&["line 14", "<instance_node>", "at most 256"]),
    ),
    (
        "instance_node_doubling_40_levels.dae",
        Some(&["node visits", "at most 1000000"]),
    ),
    ("dtd_entities.dae", Some(&["line 1", "DTD"])),
    ("truncated.dae", Some(&["not well-formed XML"])),
    ("skew_transform.dae", Some(&["line 14", "<skew>"])),
    (
        "vertices_2e8_m.dae",
        Some(&["vertex 7", "200000000", "≤ 1e6 m"]),
    ),
    ("unit_1e300.dae", Some(&["vertex 0", "e299", "≤ 1e6 m"])),
    (
        "missing_reference.dae",
        Some(&["line 8", "no element has id 'nowhere'"]),
    ),
    (
        "root_not_collada.dae",
        Some(&["line 2", "<robot>", "expected <COLLADA>"]),
    ),
    ("utf16.dae", Some(&["UTF-16"])),
    (
        "binary_count_4294967295.stl",
        Some(&["4294967295 triangles", "684"]),
    ),
    ("binary_nan_vertex.stl", Some(&["vertex 0", "NaN"])),
    (
        "binary_2e8_m.stl",
        Some(&["vertex 0", "-200000000", "≤ 1e6 m"]),
    ),
    (
        "ascii_four_vertex_facet.stl",
        Some(&["line 7", "fourth vertex", "line 2"]),
    ),
    (
        "ascii_truncated_in_facet.stl",
        Some(&["line 16", "ends inside this facet"]),
    ),
    (
        "ascii_not_a_number.stl",
        Some(&["line 13", "'x' is not a number"]),
    ),
    (
        "face_index_4294967295.obj",
        Some(&["line 10", "4294967295"]),
    ),
    ("face_index_zero.obj", Some(&["line 10", "vertex index 0"])),
    (
        "face_negative_past_start.obj",
        Some(&["line 10", "vertex index -9"]),
    ),
    (
        "face_of_two_vertices.obj",
        Some(&["line 16", "a face of 2 vertices"]),
    ),
    (
        "face_index_past_vertices.obj",
        Some(&["line 16", "vertex index 9", "8 vertices"]),
    ),
    ("vertex_nan.obj", Some(&["vertex 0", "NaN"])),
    ("vertex_2e8_m.obj", Some(&["vertex 7", "200000000"])),
    (
        "not_a_mesh.ply",
        Some(&["extension \"ply\"", ".stl", ".obj", ".dae"]),
    ),
];

#[test]
fn every_corpus_file_is_refused_with_its_place_or_loads() {
    let listed: Vec<&str> = CASES.iter().map(|(n, _)| *n).collect();
    let mut on_disk: Vec<String> = std::fs::read_dir(CORPUS)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    for name in &on_disk {
        assert!(
            listed.contains(&name.as_str()),
            "{name} is in the corpus but not in CASES"
        );
    }
    for (name, expect) in CASES {
        let mesh = corpus(name);
        match expect {
            None => {
                let r = load(&mesh).unwrap_or_else(|e| panic!("{name}: {e}"));
                assert_eq!(r.links[1].shapes.len(), 1, "{name}");
            }
            Some(parts) => {
                refused(&mesh, parts);
            }
        }
    }
}

#[test]
fn counts_are_refused_before_allocation_as_too_many() {
    // the loader would have reserved 4294967295 entries: now a count error, no allocation
    for (name, what) in [
        ("accessor_count_4294967295.dae", "positions"),
        ("input_offset_4294967295.dae", "<triangles> <input offset>"),
        (
            "node_instances_itself.dae",
            "levels of <instance_node> (a node that instances itself?)",
        ),
    ] {
        match refused(&corpus(name), &[]) {
            MeshError::TooMany {
                what: w,
                count,
                max,
                at,
            } => {
                assert_eq!(w, what, "{name}");
                assert!(count > max, "{name}");
                assert!(matches!(at, MeshPlace::Line(_)), "{name}: {at:?}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn the_valid_cubes_load_alike_in_every_format() {
    // the same unit cube in four encodings: the same eight corners, twelve triangles
    for name in [
        "valid_cube.dae",
        "valid_cube.stl",
        "valid_cube_ascii.stl",
        "valid_cube.obj",
    ] {
        let r = load(&corpus(name)).unwrap();
        let clearance::robot::Geometry::Mesh {
            vertices,
            triangles,
            ..
        } = &r.links[1].shapes[0].geometry
        else {
            panic!("{name}: not a mesh");
        };
        assert_eq!(triangles.len(), 12, "{name}");
        // STL's three corners per triangle merged: the hull gets each corner once
        assert_eq!(vertices.len(), 8, "{name}");
        for v in vertices.iter() {
            assert!(
                v.iter().all(|c| (c.abs() - 0.5).abs() < 1e-12),
                "{name}: {v}"
            );
        }
    }
}

#[test]
fn nesting_30000_deep_is_refused_before_parsing() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("deep.dae");
    let depth = 30_000;
    let text = format!(
        "<?xml version=\"1.0\"?>\n<COLLADA>\n{}{}</COLLADA>\n",
        "<node>".repeat(depth),
        "</node>".repeat(depth)
    );
    std::fs::write(&mesh, text).unwrap();
    let e = refused(
        &mesh,
        &[
            "line 3",
            "levels of element nesting",
            &format!("at most {MAX_XML_DEPTH}"),
        ],
    );
    assert!(matches!(e, MeshError::TooMany { .. }), "{e:?}");
}

#[test]
fn a_face_of_two_million_corners_is_refused_at_the_triangle_budget() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("fan.obj");
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf");
    for k in 0..MAX_MESH_TRIANGLES + 3 {
        text.push_str([" 1", " 2", " 3", " 4"][k % 4]);
    }
    text.push('\n');
    std::fs::write(&mesh, text).unwrap();
    refused(
        &mesh,
        &[
            "line 5",
            "triangles",
            &format!("at most {MAX_MESH_TRIANGLES}"),
        ],
    );
}

#[test]
fn more_distinct_vertices_than_a_hull_takes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("many.obj");
    let n = MAX_MESH_VERTICES + 1;
    let mut text = String::new();
    for k in 0..n {
        text.push_str(&format!(
            "v {} {} {}\n",
            k % 100,
            (k / 100) % 100,
            k / 10_000
        ));
    }
    for k in (1..n - 1).step_by(2) {
        text.push_str(&format!("f {k} {} {}\n", k + 1, k + 2));
    }
    std::fs::write(&mesh, text).unwrap();
    refused(
        &mesh,
        &["distinct vertices", &format!("at most {MAX_MESH_VERTICES}")],
    );
}

#[test]
fn a_binary_stl_over_the_triangle_budget_is_refused_before_reading_its_records() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("many.stl");
    let n = MAX_MESH_TRIANGLES as u64 + 1;
    let f = std::fs::File::create(&mesh).unwrap();
    f.set_len(84 + 50 * n).unwrap(); // sparse: the records are zeros, no disk used
    drop(f);
    let mut header = vec![0u8; 84];
    header[80..84].copy_from_slice(&(n as u32).to_le_bytes());
    use std::io::{Seek, Write};
    let mut f = std::fs::OpenOptions::new().write(true).open(&mesh).unwrap();
    f.seek(std::io::SeekFrom::Start(0)).unwrap();
    f.write_all(&header).unwrap();
    drop(f);
    refused(
        &mesh,
        &[
            "byte 80",
            "triangles",
            &format!("{n}"),
            &format!("at most {MAX_MESH_TRIANGLES}"),
        ],
    );
}

#[test]
fn a_file_over_the_cap_a_device_and_a_fifo_are_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.obj");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(MAX_MESH_BYTES + 1)
        .unwrap();
    refused(
        &big,
        &[
            &format!("{} bytes", MAX_MESH_BYTES + 1),
            &format!("at most {MAX_MESH_BYTES}"),
        ],
    );
    #[cfg(unix)]
    {
        let zero = dir.path().join("zero.stl");
        std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
        refused(&zero, &["not a regular file (a character device)"]);
        let fifo = dir.path().join("pipe.dae");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            refused(&fifo, &["not a regular file (a FIFO)"]);
        }
    }
}

#[test]
fn the_cli_refuses_the_1_kb_hostile_collada_file_with_exit_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = corpus("name_array_as_positions.dae");
    assert!(std::fs::metadata(&mesh).unwrap().len() < 1024);
    let urdf_path = dir.path().join("arm.urdf");
    std::fs::write(&urdf_path, urdf(&mesh)).unwrap();
    let out = common::clearance(&["robot", urdf_path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("name_array_as_positions.dae"), "{err}");
    // and a world using it: `check` refuses it the same way
    let world = dir.path().join("w.toml");
    std::fs::write(
        &world,
        format!(
            "name = \"w\"\n[robot]\nurdf = \"{}\"\ninitial_joints = [0.0]\n[task]\ntype = \"hold\"\nduration = 1.0\n",
            urdf_path.display()
        ),
    )
    .unwrap();
    let out = common::clearance(&["check", world.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("name_array_as_positions.dae"), "{err}");
}

// property: random mutations of valid meshes

/// One random edit of a mesh file's bytes; indices pick among the candidates.
#[derive(Debug, Clone)]
enum Mutation {
    /// Cut the file short.
    Truncate(prop::sample::Index),
    /// XOR one byte with a non-zero mask.
    Flip(prop::sample::Index, u8),
    /// Replace one number token (text formats) with a hostile one.
    Number(prop::sample::Index, &'static str),
    /// Overwrite four bytes at a 4-byte boundary with a huge little-endian count.
    Count(prop::sample::Index, u32),
    /// Repeat a slice of the file right after itself.
    Repeat(prop::sample::Index, prop::sample::Index),
}

const REPLACEMENTS: [&str; 14] = [
    "4294967295",
    "18446744073709551615",
    "99999999999999999999999",
    "-1",
    "0",
    "NaN",
    "inf",
    "1e300",
    "2e8",
    "-2147483648",
    "1e-320",
    "x",
    "",
    "1 2 3 4 5 6 7 8 9",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let index = any::<prop::sample::Index>;
    prop_oneof![
        2 => index().prop_map(Mutation::Truncate),
        2 => (index(), 1u8..=255).prop_map(|(i, m)| Mutation::Flip(i, m)),
        4 => (index(), prop::sample::select(&REPLACEMENTS[..])).prop_map(|(i, r)| Mutation::Number(i, r)),
        1 => (index(), prop::sample::select(&[u32::MAX, 1 << 31, 2_000_001, 100_000_000][..]))
            .prop_map(|(i, c)| Mutation::Count(i, c)),
        1 => (index(), index()).prop_map(|(a, b)| Mutation::Repeat(a, b)),
    ]
}

/// Byte ranges of the number tokens (ASCII digits, signs, points, exponents between
/// separators).
fn numbers(bytes: &[u8]) -> Vec<(usize, usize)> {
    let sep = |c: u8| c.is_ascii_whitespace() || matches!(c, b'"' | b'\'' | b'<' | b'>' | b'/');
    let mut out = Vec::new();
    let mut start = None;
    for (i, &c) in bytes.iter().chain(std::iter::once(&b' ')).enumerate() {
        match (sep(c), start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                if std::str::from_utf8(&bytes[s..i]).is_ok_and(|t| t.parse::<f64>().is_ok()) {
                    out.push((s, i));
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

fn apply(bytes: &[u8], m: &Mutation) -> Vec<u8> {
    let mut b = bytes.to_vec();
    if b.is_empty() {
        return b;
    }
    match m {
        Mutation::Truncate(i) => b.truncate(i.index(b.len())),
        Mutation::Flip(i, mask) => {
            let k = i.index(b.len());
            b[k] ^= mask;
        }
        Mutation::Number(i, with) => {
            let spans = numbers(&b);
            if !spans.is_empty() {
                let (s, e) = *i.get(&spans);
                b.splice(s..e, with.bytes());
            }
        }
        Mutation::Count(i, c) => {
            let k = i.index(b.len() / 4) * 4;
            if k + 4 <= b.len() {
                b[k..k + 4].copy_from_slice(&c.to_le_bytes());
            }
        }
        Mutation::Repeat(a, z) => {
            let (x, y) = (a.index(b.len()), z.index(b.len()));
            let (s, e) = (x.min(y), x.max(y));
            let slice = b[s..e].to_vec();
            b.splice(e..e, slice);
        }
    }
    b
}

#[test]
fn mutated_meshes_load_within_range_or_fail_naming_the_file_never_panic_or_hang() {
    let bases: Vec<(&str, Vec<u8>)> = [
        "valid_cube.dae",
        "valid_cube.stl",
        "valid_cube_ascii.stl",
        "valid_cube.obj",
        "name_array_beside_positions.dae",
    ]
    .iter()
    .map(|n| (*n, std::fs::read(corpus(n)).unwrap()))
    .chain(std::iter::once((
        "link0.stl",
        std::fs::read(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/robots/panda/meshes/collision/link0.stl"
        ))
        .unwrap(),
    )))
    .collect();
    let dir = tempfile::tempdir().unwrap();
    let config = Config {
        cases: 400,
        failure_persistence: None,
        ..Config::default()
    };
    // a fixed seed: the same cases on every run and machine
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[26; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (
        prop::sample::select((0..bases.len()).collect::<Vec<_>>()),
        prop::collection::vec(mutation(), 1..4),
    );
    let (loaded, refused) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let outcome = runner.run(&strategy, |(k, ms)| {
        let (name, base) = &bases[k];
        let bytes = ms.iter().fold(base.clone(), |b, m| apply(&b, m));
        let mesh = dir.path().join(format!("mutated-{name}"));
        std::fs::write(&mesh, &bytes).unwrap();
        // `load` fails the test on a panic or after 60 s
        match load(&mesh) {
            Ok(r) => {
                loaded.set(loaded.get() + 1);
                for s in &r.links[1].shapes {
                    if let clearance::robot::Geometry::Mesh { vertices, .. } = &s.geometry {
                        prop_assert!(
                            vertices
                                .iter()
                                .all(|v| v.iter().all(|c| c.is_finite() && c.abs() <= 1e6))
                        );
                    }
                }
                Ok(())
            }
            Err(e) => {
                refused.set(refused.get() + 1);
                let msg = e.to_string();
                prop_assert!(msg.starts_with(URDF), "{msg}");
                prop_assert!(msg.contains(&mesh.display().to_string()), "{msg}");
                if let RobotError::MeshRead { problem, .. } = &e
                    && let MeshError::Malformed { at, format, .. } = problem.as_ref()
                    && *format != "COLLADA"
                {
                    // STL and OBJ say where: a line or a byte (COLLADA's few whole-file
                    // problems, such as UTF-16, have no place)
                    prop_assert!(*at != MeshPlace::File || msg.contains("bytes"), "{msg}");
                }
                Ok(())
            }
        }
        .map_err(|e: TestCaseError| e)
    });
    if let Err(e) = outcome {
        panic!("{e}");
    }
    // the mutations reach both outcomes (guards the test itself)
    let (l, r) = (loaded.get(), refused.get());
    assert!(l >= 40 && r >= 40, "{l} loaded, {r} refused");
}

#[test]
fn mutations_do_change_the_files() {
    // guards the property test itself
    for n in ["valid_cube.dae", "valid_cube_ascii.stl", "valid_cube.obj"] {
        assert!(
            numbers(&std::fs::read(corpus(n)).unwrap()).len() > 20,
            "{n}"
        );
    }
}

#[test]
fn a_cylinder_of_20_000_cocircular_points_hulls_in_bounded_time_and_memory() {
    // parry's quickhull on coplanar, cocircular points took 8.3 s and 2.2 GB for 8 000 and
    // aborted past 6 GB for 20 000; the hull is now taken of points joggled by 1e-9 of
    // the extent, in general position (0.35 s for this one)
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("drum.obj");
    let n = 10_000;
    let mut text = String::new();
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let (x, y) = (0.1 * a.cos(), 0.1 * a.sin());
        text.push_str(&format!("v {x} {y} 0\nv {x} {y} 0.1\n"));
    }
    for k in 0..n {
        let (a, b) = (2 * k + 1, 2 * ((k + 1) % n) + 1);
        text.push_str(&format!("f {a} {b} {}\nf {a} {} {}\n", b + 1, b + 1, a + 1));
    }
    std::fs::write(&mesh, text).unwrap();
    let urdf_path = dir.path().join("drum.urdf");
    std::fs::write(&urdf_path, urdf(&mesh)).unwrap();
    let world = dir.path().join("w.toml");
    std::fs::write(
        &world,
        format!(
            "name = \"w\"\n[robot]\nurdf = \"{}\"\ninitial_joints = [0.0]\n[task]\ntype = \"hold\"\nduration = 0.01\n",
            urdf_path.display()
        ),
    )
    .unwrap();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let _ = tx.send(clearance::World::load(&world).map_err(|e| e.to_string()));
    });
    let w = match rx.recv_timeout(Duration::from_secs(60)) {
        Ok(w) => w.unwrap(),
        Err(e) => panic!("the hull did not finish in 60 s ({e:?})"),
    };
    let clearance::robot::Geometry::Mesh { vertices, .. } = &w.robot.links[1].shapes[0].geometry
    else {
        panic!("not a mesh");
    };
    // the hull of the joggled points: within 1e-9 of the extent (0.1 m) of the drum
    assert!(vertices.len() > 3 && vertices.len() <= 2 * n);
    for v in vertices.iter() {
        let r = (v.x * v.x + v.y * v.y).sqrt();
        assert!(
            (r - 0.1).abs() < 1e-9 && v.z > -1e-9 && v.z < 0.1 + 1e-9,
            "{v}"
        );
    }
}
