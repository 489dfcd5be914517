//! The MCAP export (feature `mcap`; `cargo test --release --features mcap --test
//! mcap_export`), read back with the format's own library (the `mcap` crate's `Summary`
//! and `MessageStream`): both channels with their schemas, one `/scene` message a
//! playback frame and one `/clearance` message a trace.csv row, log times increasing and
//! equal to the frames' and rows' times, each link's shapes at playback.json's pose of
//! that frame, touching bodies red, the critical points as line segments, hulls as
//! triangle lists; refusals (an existing output, a missing folder, a playback.json that
//! does not parse) with exit 2 at the command line.

mod common;

use clearance::report::mcap::{
    CLEARANCE_SCHEMA, CLEARANCE_TOPIC, ExportError, SCENE_SCHEMA, SCENE_TOPIC, export_run,
    frame_log_time, isometry, log_time, to_mcap,
};
use clearance::run::{Playback, Trace, run_to_dir};
use common::{clearance, world};
use nalgebra::Isometry3;
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;

/// Every message of `bytes`: topic → (log time, parsed JSON) in file order.
fn messages(bytes: &[u8]) -> HashMap<String, Vec<(u64, Value)>> {
    let mut out: HashMap<String, Vec<(u64, Value)>> = HashMap::new();
    for m in mcap::MessageStream::new(bytes).expect("an MCAP file") {
        let m = m.expect("a whole message");
        assert_eq!(m.channel.message_encoding, "json");
        let json: Value = serde_json::from_slice(&m.data).expect("a message is JSON");
        out.entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, json));
    }
    out
}

fn close(a: &Value, b: f64) -> bool {
    (a.as_f64().expect("a number") - b).abs() <= 1e-6 * (1.0 + b.abs())
}

/// A primitive's pose is `iso` (to f32 precision; either quaternion sign).
fn assert_pose(pose: &Value, iso: &Isometry3<f64>, what: &str) {
    let (t, q) = (iso.translation.vector, iso.rotation.coords);
    let p = &pose["position"];
    let o = &pose["orientation"];
    assert!(
        close(&p["x"], t.x) && close(&p["y"], t.y) && close(&p["z"], t.z),
        "{what}: position {p} against {t:?}"
    );
    let same = |s: f64| {
        close(&o["x"], s * q.x)
            && close(&o["y"], s * q.y)
            && close(&o["z"], s * q.z)
            && close(&o["w"], s * q.w)
    };
    assert!(
        same(1.0) || same(-1.0),
        "{what}: orientation {o} against {q:?}"
    );
}

fn entity<'a>(scene: &'a Value, id: &str) -> &'a Value {
    scene["entities"]
        .as_array()
        .expect("entities")
        .iter()
        .find(|e| e["id"] == id)
        .unwrap_or_else(|| panic!("no entity {id}"))
}

/// The frame's critical points are the scene's line segments, pair by pair.
fn assert_critical(scene: &Value, f: &clearance::run::Frame, k: usize) {
    let line = &entity(scene, "critical_points")["lines"][0];
    assert_eq!(line["type"], 2, "LINE_LIST");
    let points = line["points"].as_array().unwrap();
    assert_eq!(points.len(), 2 * f.critical.len(), "frame {k}");
    for (c, pair) in f.critical.iter().zip(points.chunks(2)) {
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            assert!(close(&pair[0][axis], f64::from(c[i])), "frame {k}");
            assert!(close(&pair[1][axis], f64::from(c[3 + i])), "frame {k}");
        }
    }
}

#[test]
fn critical_points_are_line_segments() {
    // With eq. (5) the critical points act from about 0.6 s.
    let w = world("paper_circle", &["sim.duration=1.5"]);
    let dir = tempfile::tempdir().unwrap();
    run_to_dir(&w, dir.path()).unwrap();
    let playback = read_playback(dir.path());
    let all = messages(&to_mcap(&playback).unwrap());
    let scenes = &all[SCENE_TOPIC];
    assert_eq!(scenes.len(), playback.frames.len());
    for (k, ((_, scene), f)) in scenes.iter().zip(&playback.frames).enumerate() {
        assert_critical(scene, f, k);
    }
    let drawn: usize = playback.frames.iter().map(|f| f.critical.len()).sum();
    assert!(drawn > 0, "critical points are drawn");
}

fn read_playback(dir: &Path) -> Playback {
    serde_json::from_str(&std::fs::read_to_string(dir.join("playback.json")).unwrap()).unwrap()
}

#[test]
fn a_run_reads_back_frame_by_frame() {
    // Without avoidance the arm touches an obstacle from 7.8 s (red bodies), with critical points
    // measured all along.
    let w = world(
        "paper_circle",
        &["controller.scheme=none", "sim.duration=8.0"],
    );
    let dir = tempfile::tempdir().unwrap();
    run_to_dir(&w, dir.path()).unwrap();
    let out = dir.path().join("run.mcap");
    let done = export_run(dir.path(), &out, false).unwrap();
    let playback = read_playback(dir.path());
    let trace = Trace::read(&dir.path().join("trace.csv")).unwrap();
    assert!(done.from_trace);
    assert_eq!(done.scene_messages, playback.frames.len());
    assert_eq!(done.clearance_messages, trace.len());
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(done.bytes, bytes.len() as u64);

    // The summary: two channels, each with its JSON schema, and the message counts.
    let summary = mcap::Summary::read(&bytes)
        .expect("a readable summary")
        .expect("a summary section");
    let mut topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    topics.sort();
    assert_eq!(topics, [CLEARANCE_TOPIC, SCENE_TOPIC]);
    let stats = summary.stats.as_ref().expect("statistics");
    for c in summary.channels.values() {
        let schema = c.schema.as_ref().expect("a schema");
        assert_eq!(schema.encoding, "jsonschema");
        let s: Value = serde_json::from_slice(&schema.data).expect("the schema is JSON");
        let (name, count) = match c.topic.as_str() {
            SCENE_TOPIC => (SCENE_SCHEMA, playback.frames.len()),
            _ => (CLEARANCE_SCHEMA, trace.len()),
        };
        assert_eq!(schema.name, name);
        assert_eq!(s["title"], name);
        assert_eq!(s["type"], "object");
        assert_eq!(
            stats.channel_message_counts[&c.id], count as u64,
            "{}",
            c.topic
        );
    }
    assert_eq!(stats.message_start_time, 0, "the timeline starts at t = 0");

    let all = messages(&bytes);
    let scenes = &all[SCENE_TOPIC];
    assert_eq!(scenes.len(), playback.frames.len());
    assert!(
        scenes.windows(2).all(|w| w[0].0 < w[1].0),
        "scene log times increase"
    );
    let mut red = 0;
    for (k, ((ns, scene), f)) in scenes.iter().zip(&playback.frames).enumerate() {
        assert_eq!(*ns, frame_log_time(f.t), "frame {k}'s log time");
        assert_eq!(
            entity(scene, "tool")["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000
                + entity(scene, "tool")["timestamp"]["nsec"].as_u64().unwrap(),
            *ns
        );
        for (i, (link, pose)) in playback.links.iter().zip(&f.links).enumerate() {
            let e = entity(scene, &format!("link/{}", link.name));
            assert_eq!(e["frame_id"], "world");
            let body = isometry(pose);
            // every shape of the PA10's links is a cylinder or a capsule along its y axis:
            // a Foxglove cylinder (along z), and for a capsule two end spheres
            let cylinders = e["cylinders"].as_array().unwrap();
            assert_eq!(
                cylinders.len(),
                link.shapes.len(),
                "frame {k}, {}",
                link.name
            );
            for (s, c) in link.shapes.iter().zip(cylinders) {
                assert!(s.kind == "capsule" || s.kind == "cylinder", "{}", s.kind);
                let at = body * isometry(&s.pose);
                let z_to_y = nalgebra::UnitQuaternion::from_axis_angle(
                    &nalgebra::Vector3::x_axis(),
                    -std::f64::consts::FRAC_PI_2,
                );
                assert_pose(
                    &c["pose"],
                    &(at * z_to_y),
                    &format!("frame {k}, {}", link.name),
                );
                assert!(close(&c["size"]["z"], 2.0 * f64::from(s.half_height)));
                assert!(close(&c["size"]["x"], 2.0 * f64::from(s.radius)));
                if s.kind == "cylinder" {
                    continue;
                }
                // the cylinder's axis end is the capsule's end sphere
                let top = at * nalgebra::Point3::new(0.0, f64::from(s.half_height), 0.0);
                let ends = e["spheres"].as_array().unwrap();
                assert!(ends.iter().any(|sp| {
                    let p = &sp["pose"]["position"];
                    close(&p["x"], top.x) && close(&p["y"], top.y) && close(&p["z"], top.z)
                }));
            }
            let touching = f.contacts.iter().any(|c| c[0] == i);
            let color = &cylinders[0]["color"];
            assert_eq!(close(&color["r"], 0.9) && close(&color["g"], 0.1), touching);
            red += usize::from(touching);
        }
        for (o, pose) in playback.obstacles.iter().zip(&f.obstacles) {
            let e = entity(scene, &format!("obstacle/{}", o.name));
            assert_pose(&e["spheres"][0]["pose"], &isometry(pose), &o.name);
            let shell = entity(scene, &format!("shell/{}", o.name));
            assert!(close(
                &shell["spheres"][0]["size"]["x"],
                2.0 * f64::from(o.margin_shell[0].radius)
            ));
        }
        assert_critical(scene, f, k);
    }
    assert!(
        red > 0,
        "the run without avoidance touches: some link is red"
    );

    // /clearance: one message a trace row, at its time, with its numbers and words.
    let rows = &all[CLEARANCE_TOPIC];
    assert_eq!(rows.len(), trace.len());
    assert!(
        rows.windows(2).all(|w| w[0].0 < w[1].0),
        "clearance log times increase"
    );
    let time = trace.column("time").unwrap();
    let status = trace.text("status").unwrap();
    let safe = trace.text("safe_action").unwrap();
    let tracking = trace.column("tracking_error").unwrap();
    for (k, (ns, m)) in rows.iter().enumerate() {
        assert_eq!(*ns, log_time(time[k]), "row {k}");
        assert_eq!(m["status"], status[k].as_str());
        assert_eq!(m["safe_action"], safe[k].as_str());
        assert!(close(&m["tracking_error"], tracking[k]));
        let mut least = f64::INFINITY;
        for o in &playback.obstacles {
            let c = trace.column(&format!("clearance_{}", o.name)).unwrap()[k];
            assert!(close(&m["clearance"][&o.name], c), "row {k}, {}", o.name);
            least = least.min(c);
        }
        assert!(close(&m["min_clearance"], least));
    }
    assert_eq!(rows[0].1["status"], "start");
    assert!(
        rows.iter().any(|(_, m)| m["contacts"] != ""),
        "the contacts are there"
    );

    // The metadata record names the run.
    let metadata: Vec<_> = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .filter_map(|r| match r.unwrap() {
            mcap::records::Record::Metadata(m) => Some(m),
            _ => None,
        })
        .collect();
    assert_eq!(metadata.len(), 1);
    assert_eq!(metadata[0].metadata["world"], "paper_circle");

    // An existing output is refused, and left as it was; --force replaces it.
    assert!(matches!(
        export_run(dir.path(), &out, false),
        Err(ExportError::Exists { .. })
    ));
    assert!(std::fs::read(&out).unwrap() == bytes, "left as it was");
    let dir_s = dir.path().to_str().unwrap();
    let out_s = out.to_str().unwrap();
    let cli = clearance(&["export", dir_s, "--mcap", out_s]);
    assert_eq!(cli.status.code(), Some(2));
    let err = String::from_utf8_lossy(&cli.stderr);
    assert!(
        err.contains("already exists") && err.contains("--force"),
        "{err}"
    );
    let cli = clearance(&["export", dir_s, "--mcap", out_s, "--force"]);
    assert_eq!(
        cli.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    // the same messages (the summary section's record order follows the mcap crate's
    // hash maps, so the bytes may differ)
    assert!(
        messages(&std::fs::read(&out).unwrap()) == all,
        "the export is repeatable"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn bad_input_is_named_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.mcap");
    let out_s = out.to_str().unwrap();

    // No run folder.
    let missing = dir.path().join("no_such_run");
    let cli = clearance(&["export", missing.to_str().unwrap(), "--mcap", out_s]);
    assert_eq!(cli.status.code(), Some(2));
    let err = String::from_utf8_lossy(&cli.stderr);
    assert!(
        err.contains("no_such_run") && err.contains("not a directory"),
        "{err}"
    );
    let e = export_run(&missing, &out, false).unwrap_err();
    assert!(matches!(e, ExportError::Read { .. }), "{e}");
    assert!(e.to_string().contains("playback.json"), "{e}");

    // A playback.json that does not parse: file, line and column.
    let run = dir.path().join("torn");
    std::fs::create_dir(&run).unwrap();
    std::fs::write(
        run.join("playback.json"),
        "{\"world\": \"w\",\n  \"links\": [1,",
    )
    .unwrap();
    let cli = clearance(&["export", run.to_str().unwrap(), "--mcap", out_s]);
    assert_eq!(cli.status.code(), Some(2));
    let err = String::from_utf8_lossy(&cli.stderr);
    assert!(err.contains("playback.json:2:"), "{err}");
    match export_run(&run, &out, false) {
        Err(ExportError::Parse { line: 2, .. }) => {}
        other => panic!("{other:?}"),
    }

    // A frame with fewer poses than bodies.
    std::fs::write(
        run.join("playback.json"),
        r#"{"world":"w","controller":"c","safety_margin":0.05,
            "links":[{"name":"a","shapes":[]}],"obstacles":[],
            "frames":[{"t":0,"links":[],"obstacles":[],"desired":[0,0,0],"actual":[0,0,0],
                       "critical":[],"contacts":[],"tracking_error":0,"clearance":100}]}"#,
    )
    .unwrap();
    let e = export_run(&run, &out, false).unwrap_err();
    assert!(matches!(e, ExportError::Inconsistent { .. }), "{e}");
    assert!(e.to_string().contains("frame 0 has 0 link"), "{e}");
    assert!(!out.exists(), "nothing written on bad input");
}

#[test]
fn hulls_are_triangle_lists_and_boxes_cubes() {
    // A playback as a mesh arm writes it: a hull link, a cuboid obstacle with its shell.
    let playback: Playback = serde_json::from_str(
        r#"{"world":"w","controller":"c","safety_margin":0.05,
            "links":[{"name":"hand","shapes":[{"kind":"hull","radius":0,"half_height":0,
                "half_extents":[0,0,0],"pose":[0.1,0,0,0,0,0,1],
                "vertices":[[0,0,0],[1,0,0],[0,1,0],[0,0,1]],
                "triangles":[[0,2,1],[0,1,3],[0,3,2],[1,2,3]]}]}],
            "obstacles":[{"name":"box","shapes":[{"kind":"cuboid","radius":0,"half_height":0,
                "half_extents":[0.1,0.2,0.3],"pose":[0,0,0,0,0,0,1]}]}],
            "frames":[
              {"t":0,"links":[[1,2,3,0,0,0.7071068,0.7071068]],"obstacles":[[0,0,1,0,0,0,1]],
               "desired":[0,0,0],"actual":[0,0,0],"critical":[],"contacts":[[0,0]],
               "tracking_error":0,"clearance":-0.01,"clearances":[-0.01],"status":"start",
               "safe_action":"none"},
              {"t":0.02,"links":[[1,2,3,0,0,0,1]],"obstacles":[[0,0,1,0,0,0,1]],
               "desired":[0,0,0],"actual":[0,0,0],"critical":[],"contacts":[],
               "tracking_error":0,"clearance":0.2,"clearances":[0.2],"status":"solved",
               "safe_action":"none"}]}"#,
    )
    .unwrap();
    let bytes = to_mcap(&playback).unwrap();
    let all = messages(&bytes);
    let scenes = &all[SCENE_TOPIC];
    assert_eq!(
        scenes.iter().map(|m| m.0).collect::<Vec<_>>(),
        [0, 20_000_000]
    );
    let hand = entity(&scenes[0].1, "link/hand");
    let tri = &hand["triangles"][0];
    assert_eq!(tri["points"].as_array().unwrap().len(), 4);
    assert_eq!(
        tri["indices"],
        serde_json::json!([0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3])
    );
    let f = &playback.frames[0];
    let at = isometry(&f.links[0]) * isometry(&playback.links[0].shapes[0].pose);
    assert_pose(&tri["pose"], &at, "hull");
    assert!(close(&tri["color"]["r"], 0.9), "touching: red");
    let boxed = entity(&scenes[0].1, "obstacle/box");
    assert!(close(&boxed["cubes"][0]["size"]["z"], 0.6));
    let later = entity(&scenes[1].1, "obstacle/box");
    assert!(!close(&later["cubes"][0]["color"]["r"], 0.9), "clear again");
    // Without trace.csv, /clearance comes from the frames.
    let rows = &all[CLEARANCE_TOPIC];
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0].1["contacts"], "hand:box");
    assert!(close(&rows[1].1["clearance"]["box"], 0.2));
}
