//! The static environment (issue 27, item 4): `[[environment]]` bodies (a cuboid table, a
//! mesh wedge) collide and are avoided as obstacles are but are reported apart;
//! `[judge] ignore` leaves chosen link–body pairs out of the judging and the rows;
//! `[stress] replace_obstacles`; mesh shapes and orientations.

mod common;

use clearance::physics::ObstacleShape;
use clearance::run::Summary;
use clearance::{Runner, World};
use common::{clearance, world};

/// The run of `w` to its end.
fn summary(w: &World) -> Summary {
    let mut r = Runner::new(w);
    while !r.finished() {
        r.step();
    }
    r.finish()
}

/// The table world, its text changed by `edit` (from, to), loaded as worlds/table.toml.
fn table_text(edits: &[(&str, &str)]) -> String {
    let mut text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/table.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    text
}

#[allow(clippy::result_large_err)] // the error as the loader gives it
fn load(text: &str, sets: &[&str]) -> Result<World, clearance::WorldError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    World::from_str_with(
        text,
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/table.toml")),
        &sets,
    )
}

#[test]
fn the_table_world_is_collision_free_on_both_engines_and_reports_the_table_apart() {
    for engine in ["rapier", "kinematic"] {
        let w = world("table", &[&format!("sim.engine={engine}")]);
        assert_eq!(w.obstacles.len(), 1);
        assert_eq!(w.environment.len(), 3);
        let s = summary(&w);
        assert!(s.passed(), "{engine}: {:?}", s.expectations);
        assert!(s.collision_free, "{engine}");
        // the obstacles' clearance is the ball's alone
        let obstacles: Vec<&String> = s.min_clearance.per_obstacle.keys().collect();
        assert_eq!(obstacles, ["crosser"], "{engine}");
        assert_eq!(
            s.min_clearance.overall, s.min_clearance.per_obstacle["crosser"],
            "{engine}"
        );
        // the environment's apart, with its link and body
        let e = &s.environment;
        let bodies: Vec<&String> = e.per_body.keys().collect();
        assert_eq!(bodies, ["floor", "table", "wedge"], "{engine}");
        assert_eq!(e.body.as_deref(), Some("table"), "{engine}");
        assert_eq!(e.link.as_deref(), Some("W2_link"), "{engine}");
        assert_eq!(e.min_clearance, e.per_body["table"]);
        // the wrist came within the margin of the table: its rows held it off
        let margin = w.controller.params.safety_margin;
        assert!(
            e.min_clearance > 0.02 && e.min_clearance < margin,
            "{engine}: table clearance {}",
            e.min_clearance
        );
        assert!(
            (e.per_body["floor"] - 0.72).abs() < 1e-3,
            "{engine}: the floor is 0.72 m under the base: {}",
            e.per_body["floor"]
        );
        assert_eq!(
            s.ignored_pairs,
            [["base_link".to_string(), "table".to_string()]]
        );
        println!(
            "{engine}: obstacles {:.4} m, environment {:.4} m ({} – {}), wedge {:.4} m",
            s.min_clearance.overall,
            e.min_clearance,
            e.link.as_deref().unwrap_or("-"),
            e.body.as_deref().unwrap_or("-"),
            e.per_body["wedge"]
        );
    }
}

/// The tool sent 2 cm into the tabletop: the table's rows keep the arm off it; without
/// a scheme it touches, and a touch of the table is a collision.
#[test]
fn the_controller_avoids_the_table_and_a_touch_of_it_is_a_contact() {
    let into = "task.to=[0.35, -0.1, -0.02]";
    for engine in ["kinematic", "rapier"] {
        let e = format!("sim.engine={engine}");
        let avoided = summary(&world("table", &[into, &e]));
        assert!(avoided.collision_free, "{engine}");
        assert!(
            avoided.environment.min_clearance > 0.0,
            "{engine}: {}",
            avoided.environment.min_clearance
        );
        let hit = summary(&world("table", &[into, &e, "controller.scheme=none"]));
        assert!(!hit.collision_free, "{engine}");
        let c = hit.first_contact.as_ref().expect("a contact");
        assert_eq!(c.obstacle, "table", "{engine}");
        assert!(hit.environment.min_clearance <= 0.0, "{engine}");
        assert_eq!(hit.outcome, clearance::run::Outcome::Collided);
    }
}

/// Ignored pairs are neither contacts, nor clearance, nor rows: every link ignored
/// against the table, the arm driven into it without a scheme is "collision free", the
/// table has no clearance, and no critical point is on it.
#[test]
fn ignored_pairs_are_not_judged_nor_avoided() {
    let base = world("table", &[]);
    let pairs: Vec<String> = base
        .robot
        .links
        .iter()
        .map(|l| format!("[\"{}\", \"table\"]", l.name))
        .collect();
    let text = table_text(&[(
        "ignore = [[\"base_link\", \"table\"]]",
        &format!("ignore = [{}]", pairs.join(", ")),
    )]);
    let w = load(
        &text,
        &[
            "task.to=[0.35, -0.1, -0.02]",
            "sim.engine=kinematic",
            "controller.scheme=inequality",
        ],
    )
    .unwrap();
    let table = w.obstacles.len();
    assert!(w.ignored_pairs().iter().all(|&(_, b)| b == table));
    let (rows_on_table, s) = rows_on_tabletop(&w);
    assert_eq!(rows_on_table, 0);
    assert!(s.collision_free);
    assert_eq!(s.environment.per_body["table"], 100.0);
    assert_eq!(s.ignored_pairs.len(), base.robot.links.len());
    // the same run with the pairs judged: rows on the table, and without a scheme a touch
    let (rows, judged) = rows_on_tabletop(&world(
        "table",
        &["task.to=[0.35, -0.1, -0.02]", "sim.engine=kinematic"],
    ));
    assert!(rows > 0 && judged.collision_free, "{rows}");
    let hit = summary(&world(
        "table",
        &[
            "task.to=[0.35, -0.1, -0.02]",
            "sim.engine=kinematic",
            "controller.scheme=none",
        ],
    ));
    assert!(!hit.collision_free);
}

/// The critical points of `w`'s run that lie on the tabletop (z = 0), and its summary.
fn rows_on_tabletop(w: &World) -> (usize, Summary) {
    let mut r = Runner::new(w);
    let mut rows = 0;
    while !r.finished() {
        let rec = r.step();
        rows += rec
            .command
            .critical_points
            .iter()
            .filter(|c| c.obstacle_point.z.abs() < 1e-6)
            .count();
    }
    (rows, r.finish())
}

#[test]
fn the_base_on_its_table_must_be_ignored_or_lifted() {
    let text = table_text(&[("ignore = [[\"base_link\", \"table\"]]", "")]);
    let e = load(&text, &[]).unwrap_err();
    assert!(
        e.message
            .contains("obstacle 'table' starts inside link 'base_link'"),
        "{}",
        e.message
    );
    // a small gap instead of the ignore
    let text = table_text(&[
        ("ignore = [[\"base_link\", \"table\"]]", ""),
        (
            "position = [0.2, 0.0, -0.36]",
            "position = [0.2, 0.0, -0.361]",
        ),
    ]);
    let w = load(&text, &[]).unwrap();
    assert!(w.ignore.is_empty());
}

#[test]
fn ignore_names_are_checked_with_the_valid_ones() {
    let cases = [
        (
            "[[\"base_lnk\", \"table\"]]",
            "unknown link 'base_lnk'; the chain's links are: base_link, S1_link",
        ),
        (
            "[[\"base_link\", \"tabel\"]]",
            "unknown body 'tabel'; the obstacles and environment bodies are: crosser, table, floor, wedge",
        ),
        ("[[\"base_link\"]]", "each entry is a [link, body] pair"),
        (
            "[[\"base_link\", \"table\"], [\"base_link\", \"table\"]]",
            "given twice",
        ),
    ];
    for (ignore, wanted) in cases {
        let text = table_text(&[("[[\"base_link\", \"table\"]]", ignore)]);
        let e = load(&text, &[]).unwrap_err();
        assert!(e.message.contains(wanted), "{ignore}: {}", e.message);
        assert!(e.location.contains("table.toml:"), "{}", e.location);
    }
    // on the command line: the file, line and column, and exit 2
    let root = env!("CARGO_MANIFEST_DIR");
    let text = table_text(&[
        ("../urdf/pa10.urdf", &format!("{root}/urdf/pa10.urdf")),
        (
            "meshes/wedge.obj",
            &format!("{root}/worlds/meshes/wedge.obj"),
        ),
        (
            "[[\"base_link\", \"table\"]]",
            "[[\"base_link\", \"tabel\"]]",
        ),
    ]);
    let file = std::env::temp_dir().join(format!("clearance-ignore-{}.toml", std::process::id()));
    std::fs::write(&file, &text).unwrap();
    let o = clearance(&["check", file.to_str().unwrap()]);
    std::fs::remove_file(&file).ok();
    assert_eq!(o.status.code(), Some(2));
    // the message as one line (the renderer wraps it)
    let err = String::from_utf8_lossy(&o.stderr).replace("\n  │ ", " ");
    let line = 1 + text[..text.find("\"tabel\"").unwrap()]
        .matches('\n')
        .count();
    assert!(
        err.contains(&format!(
            "clearance-ignore-{}.toml:{line}:",
            std::process::id()
        )),
        "{err}"
    );
    assert!(err.contains("unknown body 'tabel'"), "{err}");
    assert!(err.contains("crosser, table, floor, wedge"), "{err}");
}

#[test]
fn clearance_run_states_the_environment_and_the_ignored_pairs() {
    let dir = std::env::temp_dir().join(format!("clearance-env-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let o = clearance(&[
        "run",
        "worlds/table.toml",
        "--set",
        "sim.engine=kinematic",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("environment: min clearance 30.0 mm"), "{out}");
    assert!(out.contains("(link W2_link – table)"), "{out}");
    assert!(out.contains("([judge] ignore): base_link–table"), "{out}");
    // summary.json, playback.json and trace.csv name the environment bodies
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["environment"]["body"], "table");
    assert_eq!(summary["ignored_pairs"][0][1], "table");
    let playback: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("playback.json")).unwrap()).unwrap();
    let env: Vec<(String, bool)> = playback["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            (
                o["name"].as_str().unwrap().to_string(),
                o["environment"].as_bool().unwrap_or(false),
            )
        })
        .collect();
    assert_eq!(
        env,
        [
            ("crosser".into(), false),
            ("table".into(), true),
            ("floor".into(), true),
            ("wedge".into(), true)
        ]
    );
    let trace = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let header = trace.lines().next().unwrap();
    assert!(
        header.contains("clearance_crosser,clearance_table,clearance_floor,clearance_wedge"),
        "{header}"
    );
    // events name the table when the wrist enters its margin
    let events = std::fs::read_to_string(dir.join("events.jsonl")).unwrap();
    assert!(
        events
            .lines()
            .any(|l| l.contains("margin_enter") && l.contains("\"obstacle\":\"table\"")),
        "{events}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stress_can_replace_the_obstacles_and_keeps_the_environment() {
    let spec = |replace: bool| {
        format!(
            "\n[stress]\nobstacles = [2, 2]\nradius = [0.03, 0.03]\nspeed = [0.05, 0.05]\nmotions = [\"crossing\"]\nspawn = [0.6, 0.8]\nreplace_obstacles = {replace}\n"
        )
    };
    for replace in [false, true] {
        let text = table_text(&[]) + &spec(replace);
        let w = load(&text, &[]).unwrap();
        let st = w.stress.clone().unwrap();
        assert_eq!(st.replace_obstacles, replace);
        let sc = clearance::stress::scenario(&w, &st, 7).unwrap();
        let names: Vec<&str> = sc.world.obstacles.iter().map(|o| o.name.as_str()).collect();
        if replace {
            assert_eq!(names, ["s0", "s1"]);
        } else {
            assert_eq!(names, ["crosser", "s0", "s1"]);
        }
        assert_eq!(sc.world.environment.len(), 3);
        // the scenario's own text loads to the same bodies (its mesh path made absolute)
        let again = World::from_str_with(&sc.text, std::path::Path::new("/nowhere/s.toml"), &[])
            .unwrap_or_else(|e| panic!("{e}"));
        let again_names: Vec<&str> = again.obstacles.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(again_names, names);
        assert_eq!(again.environment, sc.world.environment);
    }
}

#[test]
fn a_mesh_is_its_convex_hull_placed_by_position_and_orientation() {
    let w = world("table", &[]);
    let wedge = w.environment.iter().find(|e| e.name == "wedge").unwrap();
    let ObstacleShape::Mesh { vertices, source } = &wedge.shape else {
        panic!("a mesh")
    };
    assert_eq!(vertices.len(), 6, "the wedge's six corners");
    assert_eq!(&**source, "wedge.obj");
    // yaw 0.5 rad: the corner (0.06, 0.08, 0) of the mesh lies at its rotation
    let corner = nalgebra::Point3::new(0.06, 0.08, 0.0);
    let placed = wedge.start_pose() * corner;
    let (c, s) = (0.5f64.cos(), 0.5f64.sin());
    let want = nalgebra::Point3::new(0.45 + 0.06 * c - 0.08 * s, 0.25 + 0.06 * s + 0.08 * c, 0.0);
    assert!((placed - want).norm() < 1e-12);
    // a mesh obstacle, scaled: a wedge twice the size, 2 m away in x, its clearance
    // at the start measured on the scaled hull's nearest face (x = 2 - 0.12 = 1.88)
    let text = table_text(&[])
        + "\n[[obstacle]]\nname = \"big_wedge\"\nshape = { type = \"mesh\", file = \"meshes/wedge.obj\", scale = [2.0, 2.0, 2.0] }\nposition = [2.0, 0.0, 0.5]\n";
    let w = load(&text, &[]).unwrap();
    let o = w.obstacles.iter().find(|o| o.name == "big_wedge").unwrap();
    let (d, _) = w.clearance_at_start(o).unwrap();
    assert!(d > 1.0 && d < 1.88, "{d}");
    // a cuboid turned a quarter about z swaps its x and y extents
    let slab = |yaw: f64| {
        let text = table_text(&[])
            + &format!(
                "\n[[obstacle]]\nname = \"slab\"\nshape = {{ type = \"cuboid\", half_extents = [0.4, 0.02, 0.02] }}\nposition = [0.0, 0.7, 0.2]\norientation = [0.0, 0.0, {yaw}]\n"
            );
        let w = load(&text, &[]).unwrap();
        let o = w
            .obstacles
            .iter()
            .find(|o| o.name == "slab")
            .unwrap()
            .clone();
        w.clearance_at_start(&o).unwrap().0
    };
    let (flat, turned) = (slab(0.0), slab(std::f64::consts::FRAC_PI_2));
    assert!(turned < flat - 0.3, "turned {turned} m, flat {flat} m");
}

#[test]
fn mesh_shapes_refuse_bad_files_and_scales_with_the_place() {
    let cases = [
        (
            "file = \"meshes/wedge.obj\"",
            "file = \"meshes/none.obj\"",
            "no mesh file at",
        ),
        (
            "file = \"meshes/wedge.obj\"",
            "file = \"meshes/wedge.obj\", scale = [1.0, 0.0, 1.0]",
            "scale must be three numbers > 0",
        ),
        (
            "file = \"meshes/wedge.obj\"",
            "file = \"../tests/data/hostile_meshes/vertex_nan.obj\"",
            "vertex_nan.obj",
        ),
        (
            "{ type = \"mesh\", file = \"meshes/wedge.obj\" }",
            "{ type = \"mesh\" }",
            "a mesh shape needs `file`",
        ),
        (
            "{ type = \"mesh\", file = \"meshes/wedge.obj\" }",
            "{ type = \"mesh\", file = \"meshes/wedge.obj\", radius = 0.1 }",
            "`radius` does not apply to a mesh shape (it takes: file, scale)",
        ),
        (
            "orientation = [0.0, 0.0, 0.5]",
            "orientation = [0.0, 0.0, 500.0]",
            "orientation must be [roll, pitch, yaw]",
        ),
        (
            "name = \"floor\"",
            "name = \"crosser\"",
            "body name 'crosser' is used twice",
        ),
    ];
    for (from, to, wanted) in cases {
        let e = load(&table_text(&[(from, to)]), &[]).unwrap_err();
        assert!(e.message.contains(wanted), "{to}: {}", e.message);
        assert!(e.location.contains("table.toml:"), "{to}: {}", e.location);
    }
}

#[test]
fn a_world_built_in_code_takes_environment_bodies_checked() {
    use clearance::{Body, Obstacle, Point3, Task, Vector3};
    let robot = common::pa10();
    let q0 = [0.0, -0.785, 0.0, 1.571, 0.0, -0.785, 0.0];
    let task = Task::Line {
        to: Point3::new(0.1, 0.1, 1.0),
        duration: 1.0,
    };
    let w = World::new("in_code", robot, &q0, task).unwrap();
    let table = Obstacle::new(
        "table",
        ObstacleShape::Cuboid {
            half_extents: Vector3::new(0.6, 0.6, 0.36),
        },
        Point3::new(0.2, 0.0, -0.36),
        Body::Fixed,
    );
    // the base stands on it: refused until the pair is ignored
    let e = w.clone().with_environment(table.clone()).unwrap_err();
    assert!(
        e.message.contains("starts inside link 'base_link'"),
        "{}",
        e.message
    );
    let moving = Obstacle {
        body: Body::Kinematic(clearance::trajectory::Motion::Linear {
            velocity: Vector3::x(),
        }),
        ..table.clone()
    };
    let e = w.clone().with_environment(moving).unwrap_err();
    assert!(e.message.contains("must be fixed"), "{}", e.message);
    let mut w = w;
    w.ignore.push(("base_link".into(), "table".into()));
    let w = w.with_environment(table).unwrap();
    assert_eq!(w.ignored_pairs(), [(0, 0)]);
    let s = summary(&w);
    assert!(s.collision_free);
    assert_eq!(s.environment.body.as_deref(), Some("table"));
}
