//! A run exported to MCAP for Foxglove (feature `mcap`): `clearance export DIR --mcap
//! OUT.mcap`. One timeline, log time = simulated time in ns:
//!
//! - `/scene`, one `foxglove.SceneUpdate` a playback frame (JSON messages, `jsonschema`
//!   schema): an entity per link and per obstacle with its collision shapes in the world
//!   frame at that frame's pose (balls and points as spheres, cuboids as cubes,
//!   cylinders, capsules as a cylinder and two spheres, hulls as triangle lists), red when
//!   it touches, each obstacle's margin shell (translucent), the critical points as line
//!   segments link point → partner point and the desired and simulated tool points;
//! - `/clearance`, one message a simulated step (trace.csv; without one, a playback
//!   frame): the time, each obstacle's clearance and the smallest, the tracking error,
//!   the main QP's status and the safe action, and the contacts.
//!
//! The file holds uncompressed chunks (the `mcap` crate without its zstd and lz4 C
//! libraries), an index, and a metadata record `clearance` with the world, controller and
//! safety margin.

use crate::input::ReadError;
use crate::run::trace::col;
use crate::run::{BodyView, Frame, PackedPose, Playback, ShapeView, Trace, TraceError};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// The scene's topic.
pub const SCENE_TOPIC: &str = "/scene";
/// The per-step clearance topic.
pub const CLEARANCE_TOPIC: &str = "/clearance";
/// The scene's schema name (Foxglove's).
pub const SCENE_SCHEMA: &str = "foxglove.SceneUpdate";
/// The clearance messages' schema name.
pub const CLEARANCE_SCHEMA: &str = "clearance.Clearance";
/// The frame every scene entity is posed in.
pub const WORLD_FRAME: &str = "world";

/// Why a run could not be exported.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// A run file could not be read (a missing run folder among them).
    #[error("{path}: cannot read ({source}); expected the outputs of `clearance run`")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: ReadError,
    },
    /// playback.json does not parse.
    #[error("{path}:{line}:{column}: {message}; expected the playback.json of `clearance run`")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// playback.json parses but does not hold together (a frame with another number of
    /// poses than bodies), or trace.csv lacks a column the export needs.
    #[error("{path}: {message}")]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// What does not fit.
        message: String,
    },
    /// trace.csv could not be read or parsed.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// The output exists and replacing it was not asked for.
    #[error("{path}: already exists; not replaced")]
    Exists {
        /// The output.
        path: PathBuf,
    },
    /// The output could not be written.
    #[error("{path}: cannot write ({source})")]
    Write {
        /// The output.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The MCAP writer refused (its message).
    #[error("{path}: cannot encode MCAP: {message}")]
    Encode {
        /// The output.
        path: PathBuf,
        /// The writer's message.
        message: String,
    },
}

/// What an export wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exported {
    /// `/scene` messages (the playback's frames).
    pub scene_messages: usize,
    /// `/clearance` messages (trace.csv's rows, or the frames without one).
    pub clearance_messages: usize,
    /// Whether `/clearance` came from trace.csv (else from the frames).
    pub from_trace: bool,
    /// The file's size \[bytes\].
    pub bytes: u64,
}

/// Reads `dir`'s playback.json and (when there) trace.csv and writes them to `out` as
/// MCAP (written beside `out` and put in place whole; an existing `out` is refused
/// unless `replace`). Errors name the file.
pub fn export_run(dir: &Path, out: &Path, replace: bool) -> Result<Exported, ExportError> {
    if !replace && out.exists() {
        return Err(ExportError::Exists {
            path: out.to_path_buf(),
        });
    }
    let path = dir.join(crate::run::PLAYBACK);
    let playback = read_playback(&path)?;
    check_playback(&playback, &path)?;
    let trace_path = dir.join(crate::run::TRACE);
    let trace = match trace_path.exists() {
        true => Some(Trace::read(&trace_path)?),
        false => None,
    };
    let clearance = match &trace {
        Some(t) => trace_messages(&playback, t, &trace_path)?,
        None => playback
            .frames
            .iter()
            .map(|f| frame_message(&playback, f))
            .collect(),
    };
    let write_err = |source| ExportError::Write {
        path: out.to_path_buf(),
        source,
    };
    let mut file = crate::run::AtomicFile::create(out).map_err(write_err)?;
    write_mcap(&mut file, &playback, &clearance).map_err(|e| match e {
        McapFail::Io(source) => ExportError::Write {
            path: out.to_path_buf(),
            source,
        },
        McapFail::Encode(message) => ExportError::Encode {
            path: out.to_path_buf(),
            message,
        },
    })?;
    let bytes = file.stream_position().map_err(write_err)?;
    match replace {
        true => file.commit(),
        false => file.commit_new(),
    }
    .map_err(|source| match source.kind() {
        std::io::ErrorKind::AlreadyExists => ExportError::Exists {
            path: out.to_path_buf(),
        },
        _ => ExportError::Write {
            path: out.to_path_buf(),
            source,
        },
    })?;
    Ok(Exported {
        scene_messages: playback.frames.len(),
        clearance_messages: clearance.len(),
        from_trace: trace.is_some(),
        bytes,
    })
}

/// Reads and parses a playback.json.
pub fn read_playback(path: &Path) -> Result<Playback, ExportError> {
    let text = crate::input::read_text(path, crate::input::MAX_PLAYBACK_BYTES).map_err(|e| {
        ExportError::Read {
            path: path.to_path_buf(),
            source: e,
        }
    })?;
    serde_json::from_str(&text).map_err(|e| ExportError::Parse {
        path: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })
}

/// Every frame's poses and clearances against the bodies, every hull's indices against
/// its vertices: what the export indexes.
fn check_playback(p: &Playback, path: &Path) -> Result<(), ExportError> {
    let fail = |message: String| ExportError::Inconsistent {
        path: path.to_path_buf(),
        message,
    };
    for (k, f) in p.frames.iter().enumerate() {
        if f.links.len() != p.links.len() || f.obstacles.len() != p.obstacles.len() {
            return Err(fail(format!(
                "frame {k} has {} link and {} obstacle poses; expected {} and {}",
                f.links.len(),
                f.obstacles.len(),
                p.links.len(),
                p.obstacles.len()
            )));
        }
        if !f.clearances.is_empty() && f.clearances.len() != p.obstacles.len() {
            return Err(fail(format!(
                "frame {k} has {} clearances; expected one per obstacle ({})",
                f.clearances.len(),
                p.obstacles.len()
            )));
        }
        if let Some(c) = f
            .contacts
            .iter()
            .find(|[l, o]| *l >= p.links.len() || *o >= p.obstacles.len())
        {
            return Err(fail(format!(
                "frame {k}: contact {c:?} names no link and obstacle"
            )));
        }
        if k > 0 && f.t < p.frames[k - 1].t {
            return Err(fail(format!(
                "frame {k}'s time {} s is before the frame before it",
                f.t
            )));
        }
    }
    for b in p.links.iter().chain(&p.obstacles) {
        for s in b.shapes.iter().chain(&b.margin_shell) {
            let n = s.vertices.len() as u32;
            if s.triangles.iter().flatten().any(|&i| i >= n) {
                return Err(fail(format!(
                    "{}: a hull triangle indexes past its {n} vertices",
                    b.name
                )));
            }
        }
    }
    Ok(())
}

/// Simulated time \[s\] as a log time \[ns\]: from the number as written (an f32's
/// shortest decimal form, so 9.995 s is 9 995 000 000 ns), never negative.
pub fn log_time(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// A playback frame's time as a log time (through its decimal form, see [`log_time`]).
pub fn frame_log_time(t: f32) -> u64 {
    log_time(t.to_string().parse::<f64>().unwrap_or(f64::from(t)))
}

// ---- messages -------------------------------------------------------------------------

#[derive(Serialize, Clone, Copy)]
struct Time {
    sec: u64,
    nsec: u64,
}

impl Time {
    fn of(ns: u64) -> Time {
        Time {
            sec: ns / 1_000_000_000,
            nsec: ns % 1_000_000_000,
        }
    }
}

#[derive(Serialize, Clone, Copy)]
struct Xyz {
    x: f32,
    y: f32,
    z: f32,
}

#[derive(Serialize, Clone, Copy)]
struct Xyzw {
    x: f32,
    y: f32,
    z: f32,
    w: f32,
}

#[derive(Serialize, Clone, Copy)]
struct Pose {
    position: Xyz,
    orientation: Xyzw,
}

#[derive(Serialize, Clone, Copy)]
struct Color {
    r: f32,
    g: f32,
    b: f32,
    a: f32,
}

#[derive(Serialize)]
struct Shaped {
    pose: Pose,
    size: Xyz,
    color: Color,
}

#[derive(Serialize)]
struct Cylinder {
    pose: Pose,
    size: Xyz,
    bottom_scale: f32,
    top_scale: f32,
    color: Color,
}

#[derive(Serialize)]
struct Line {
    /// 2: LINE_LIST (pairs of points).
    #[serde(rename = "type")]
    kind: u8,
    pose: Pose,
    thickness: f32,
    scale_invariant: bool,
    points: Vec<Xyz>,
    color: Color,
    colors: Vec<Color>,
    indices: Vec<u32>,
}

#[derive(Serialize)]
struct Triangles {
    pose: Pose,
    points: Vec<Xyz>,
    color: Color,
    colors: Vec<Color>,
    indices: Vec<u32>,
}

#[derive(Serialize)]
struct KeyValue {
    key: &'static str,
    value: String,
}

#[derive(Serialize)]
struct Entity {
    timestamp: Time,
    frame_id: &'static str,
    id: String,
    lifetime: Time,
    frame_locked: bool,
    metadata: Vec<KeyValue>,
    arrows: [(); 0],
    cubes: Vec<Shaped>,
    spheres: Vec<Shaped>,
    cylinders: Vec<Cylinder>,
    lines: Vec<Line>,
    triangles: Vec<Triangles>,
    texts: [(); 0],
    models: [(); 0],
}

impl Entity {
    fn new(at: Time, id: String, kind: &'static str) -> Entity {
        Entity {
            timestamp: at,
            frame_id: WORLD_FRAME,
            id,
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: vec![KeyValue {
                key: "kind",
                value: kind.into(),
            }],
            arrows: [],
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: [],
            models: [],
        }
    }
}

#[derive(Serialize)]
struct SceneUpdate {
    deletions: [(); 0],
    entities: Vec<Entity>,
}

/// One `/clearance` message.
#[derive(Serialize)]
struct ClearanceMsg {
    timestamp: Time,
    /// Simulated time \[s\].
    t: f64,
    /// Smallest clearance over the obstacles \[m\].
    min_clearance: f64,
    /// Each obstacle's clearance \[m\], by name.
    clearance: BTreeMap<String, f64>,
    tracking_error: f64,
    status: String,
    safe_action: String,
    contacts: String,
    #[serde(skip)]
    log_time: u64,
}

const LINK: Color = Color {
    r: 0.62,
    g: 0.66,
    b: 0.74,
    a: 1.0,
};
const OBSTACLE: Color = Color {
    r: 0.35,
    g: 0.62,
    b: 0.35,
    a: 1.0,
};
const SHELL: Color = Color {
    r: 0.35,
    g: 0.62,
    b: 0.35,
    a: 0.15,
};
const TOUCHING: Color = Color {
    r: 0.9,
    g: 0.1,
    b: 0.1,
    a: 1.0,
};
const CRITICAL: Color = Color {
    r: 1.0,
    g: 0.0,
    b: 1.0,
    a: 1.0,
};
const DESIRED: Color = Color {
    r: 1.0,
    g: 0.55,
    b: 0.0,
    a: 1.0,
};
const ACTUAL: Color = Color {
    r: 0.1,
    g: 0.35,
    b: 0.95,
    a: 1.0,
};

/// A packed pose as an isometry (its quaternion taken as stored).
pub fn isometry(p: &PackedPose) -> Isometry3<f64> {
    let f = |k: usize| f64::from(p[k]);
    Isometry3::from_parts(
        Translation3::new(f(0), f(1), f(2)),
        UnitQuaternion::new_unchecked(Quaternion::new(f(6), f(3), f(4), f(5))),
    )
}

fn pose_of(iso: &Isometry3<f64>) -> Pose {
    let (t, q) = (iso.translation.vector, iso.rotation.coords);
    Pose {
        position: Xyz {
            x: t.x as f32,
            y: t.y as f32,
            z: t.z as f32,
        },
        orientation: Xyzw {
            x: q.x as f32,
            y: q.y as f32,
            z: q.z as f32,
            w: q.w as f32,
        },
    }
}

fn xyz(v: [f32; 3]) -> Xyz {
    Xyz {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

fn cube(d: f32) -> Xyz {
    Xyz { x: d, y: d, z: d }
}

/// `shape` at `body` (world frame) into `e`, in `color`. Playback's capsules and
/// cylinders run along their local y axis, Foxglove's cylinders along z.
fn add_shape(e: &mut Entity, body: &Isometry3<f64>, s: &ShapeView, color: Color) {
    let at = body * isometry(&s.pose);
    let z_to_y = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
    let sphere = |e: &mut Entity, at: &Isometry3<f64>, r: f32| {
        e.spheres.push(Shaped {
            pose: pose_of(at),
            size: cube(2.0 * r),
            color,
        })
    };
    match s.kind.as_str() {
        "cuboid" => e.cubes.push(Shaped {
            pose: pose_of(&at),
            size: xyz(s.half_extents.map(|h| 2.0 * h)),
            color,
        }),
        "cylinder" | "capsule" => {
            e.cylinders.push(Cylinder {
                pose: pose_of(&(at * z_to_y)),
                size: Xyz {
                    x: 2.0 * s.radius,
                    y: 2.0 * s.radius,
                    z: 2.0 * s.half_height,
                },
                bottom_scale: 1.0,
                top_scale: 1.0,
                color,
            });
            if s.kind == "capsule" {
                for sign in [-1.0, 1.0] {
                    let end = at * Translation3::new(0.0, sign * f64::from(s.half_height), 0.0);
                    sphere(e, &end, s.radius);
                }
            }
        }
        "hull" => e.triangles.push(Triangles {
            pose: pose_of(&at),
            points: s.vertices.iter().map(|&v| xyz(v)).collect(),
            color,
            colors: Vec::new(),
            indices: s.triangles.iter().flatten().copied().collect(),
        }),
        // "ball", "point"
        _ => sphere(e, &at, s.radius),
    }
}

fn body_entity(
    at: Time,
    id: String,
    kind: &'static str,
    b: &BodyView,
    pose: &PackedPose,
    color: Color,
    shell: bool,
) -> Entity {
    let mut e = Entity::new(at, id, kind);
    let body = isometry(pose);
    let shapes = if shell { &b.margin_shell } else { &b.shapes };
    for s in shapes {
        add_shape(&mut e, &body, s, color);
    }
    e
}

/// The scene of frame `f`.
fn scene(p: &Playback, f: &Frame, ns: u64) -> SceneUpdate {
    let at = Time::of(ns);
    let touching_link = |i: usize| f.contacts.iter().any(|c| c[0] == i);
    let touching_obstacle = |i: usize| f.contacts.iter().any(|c| c[1] == i);
    let mut entities = Vec::new();
    for (i, (b, pose)) in p.links.iter().zip(&f.links).enumerate() {
        let color = if touching_link(i) { TOUCHING } else { LINK };
        entities.push(body_entity(
            at,
            format!("link/{}", b.name),
            "link",
            b,
            pose,
            color,
            false,
        ));
    }
    for (i, (b, pose)) in p.obstacles.iter().zip(&f.obstacles).enumerate() {
        let color = if touching_obstacle(i) {
            TOUCHING
        } else {
            OBSTACLE
        };
        entities.push(body_entity(
            at,
            format!("obstacle/{}", b.name),
            "obstacle",
            b,
            pose,
            color,
            false,
        ));
        if !b.margin_shell.is_empty() {
            entities.push(body_entity(
                at,
                format!("shell/{}", b.name),
                "margin_shell",
                b,
                pose,
                SHELL,
                true,
            ));
        }
    }
    let mut critical = Entity::new(at, "critical_points".into(), "critical_points");
    critical.lines.push(Line {
        kind: 2,
        pose: pose_of(&Isometry3::identity()),
        thickness: 3.0,
        scale_invariant: true,
        points: f
            .critical
            .iter()
            .flat_map(|c| [xyz([c[0], c[1], c[2]]), xyz([c[3], c[4], c[5]])])
            .collect(),
        color: CRITICAL,
        colors: Vec::new(),
        indices: Vec::new(),
    });
    entities.push(critical);
    let mut tool = Entity::new(at, "tool".into(), "tool");
    for (p, color) in [(f.desired, DESIRED), (f.actual, ACTUAL)] {
        let iso = Isometry3::translation(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        tool.spheres.push(Shaped {
            pose: pose_of(&iso),
            size: cube(0.012),
            color,
        });
    }
    entities.push(tool);
    SceneUpdate {
        deletions: [],
        entities,
    }
}

/// A `/clearance` message from a playback frame (no trace.csv).
fn frame_message(p: &Playback, f: &Frame) -> ClearanceMsg {
    let ns = frame_log_time(f.t);
    let contacts = f
        .contacts
        .iter()
        .map(|[l, o]| format!("{}:{}", p.links[*l].name, p.obstacles[*o].name))
        .collect::<Vec<_>>()
        .join(";");
    ClearanceMsg {
        timestamp: Time::of(ns),
        t: f64::from(f.t),
        min_clearance: f64::from(f.clearance),
        clearance: p
            .obstacles
            .iter()
            .zip(&f.clearances)
            .map(|(o, &c)| (o.name.clone(), f64::from(c)))
            .collect(),
        tracking_error: f64::from(f.tracking_error),
        status: f.status.clone(),
        safe_action: f.safe_action.clone(),
        contacts,
        log_time: ns,
    }
}

/// One `/clearance` message a row of trace.csv.
fn trace_messages(p: &Playback, t: &Trace, path: &Path) -> Result<Vec<ClearanceMsg>, ExportError> {
    let missing = |name: &str| ExportError::Inconsistent {
        path: path.to_path_buf(),
        message: format!(
            "no column '{name}'; expected the trace.csv of the run that wrote playback.json"
        ),
    };
    let number = |name: &str| t.column(name).ok_or_else(|| missing(name));
    let text = |name: &str| t.text(name).ok_or_else(|| missing(name));
    let time = number(col::TIME)?;
    let tracking = number(col::TRACKING_ERROR)?;
    let (status, safe, contacts) = (
        text(col::STATUS)?,
        text(col::SAFE_ACTION)?,
        text(col::CONTACTS)?,
    );
    let obstacles = p
        .obstacles
        .iter()
        .map(|o| Ok((o.name.clone(), number(&col::clearance(&o.name))?)))
        .collect::<Result<Vec<_>, ExportError>>()?;
    Ok((0..t.len())
        .map(|k| {
            let ns = log_time(time[k]);
            let clearance: BTreeMap<String, f64> =
                obstacles.iter().map(|(n, c)| (n.clone(), c[k])).collect();
            ClearanceMsg {
                timestamp: Time::of(ns),
                t: time[k],
                min_clearance: clearance
                    .values()
                    .copied()
                    .fold(crate::control::FAR, f64::min),
                clearance,
                tracking_error: tracking[k],
                status: status[k].clone(),
                safe_action: safe[k].clone(),
                contacts: contacts[k].clone(),
                log_time: ns,
            }
        })
        .collect())
}

// ---- schemas --------------------------------------------------------------------------

fn number() -> Value {
    json!({ "type": "number" })
}

fn object(title: &str, props: &[(&str, Value)]) -> Value {
    let properties: serde_json::Map<String, Value> = props
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    json!({ "type": "object", "title": title, "properties": properties })
}

fn array(items: Value) -> Value {
    json!({ "type": "array", "items": items })
}

fn time_schema(title: &str) -> Value {
    object(
        title,
        &[
            ("sec", json!({ "type": "integer", "minimum": 0 })),
            (
                "nsec",
                json!({ "type": "integer", "minimum": 0, "maximum": 999_999_999 }),
            ),
        ],
    )
}

/// The JSON Schema of `foxglove.SceneUpdate` for the fields written here, after the
/// Foxglove schemas (MIT): SceneUpdate, SceneEntity, CubePrimitive, SpherePrimitive,
/// CylinderPrimitive, LinePrimitive, TriangleListPrimitive, Pose, Vector3, Point3,
/// Quaternion, Color, KeyValuePair, time and duration. The primitives this export never
/// writes (arrows, texts, models) and deletions are arrays left empty.
pub fn scene_schema() -> Value {
    let vector = |title: &str| object(title, &[("x", number()), ("y", number()), ("z", number())]);
    let quaternion = object(
        "foxglove.Quaternion",
        &[
            ("x", number()),
            ("y", number()),
            ("z", number()),
            ("w", number()),
        ],
    );
    let pose = object(
        "foxglove.Pose",
        &[
            ("position", vector("foxglove.Vector3")),
            ("orientation", quaternion),
        ],
    );
    let unit = json!({ "type": "number", "minimum": 0, "maximum": 1 });
    let color = object(
        "foxglove.Color",
        &[
            ("r", unit.clone()),
            ("g", unit.clone()),
            ("b", unit.clone()),
            ("a", unit),
        ],
    );
    let shaped = |title: &str| {
        object(
            title,
            &[
                ("pose", pose.clone()),
                ("size", vector("foxglove.Vector3")),
                ("color", color.clone()),
            ],
        )
    };
    let cylinder = object(
        "foxglove.CylinderPrimitive",
        &[
            ("pose", pose.clone()),
            ("size", vector("foxglove.Vector3")),
            ("bottom_scale", number()),
            ("top_scale", number()),
            ("color", color.clone()),
        ],
    );
    let line_type = json!({
        "title": "foxglove.LineType",
        "description": "0: LINE_STRIP, 1: LINE_LOOP, 2: LINE_LIST",
        "oneOf": [
            { "title": "LINE_STRIP", "const": 0 },
            { "title": "LINE_LOOP", "const": 1 },
            { "title": "LINE_LIST", "const": 2 }
        ]
    });
    let indices = array(json!({ "type": "integer", "minimum": 0 }));
    let line = object(
        "foxglove.LinePrimitive",
        &[
            ("type", line_type),
            ("pose", pose.clone()),
            ("thickness", json!({ "type": "number", "minimum": 0 })),
            ("scale_invariant", json!({ "type": "boolean" })),
            ("points", array(vector("foxglove.Point3"))),
            ("color", color.clone()),
            ("colors", array(color.clone())),
            ("indices", indices.clone()),
        ],
    );
    let triangles = object(
        "foxglove.TriangleListPrimitive",
        &[
            ("pose", pose.clone()),
            ("points", array(vector("foxglove.Point3"))),
            ("color", color.clone()),
            ("colors", array(color.clone())),
            ("indices", indices),
        ],
    );
    let key_value = object(
        "foxglove.KeyValuePair",
        &[
            ("key", json!({ "type": "string" })),
            ("value", json!({ "type": "string" })),
        ],
    );
    let unused = array(json!({}));
    let entity = object(
        "foxglove.SceneEntity",
        &[
            ("timestamp", time_schema("time")),
            ("frame_id", json!({ "type": "string" })),
            ("id", json!({ "type": "string" })),
            ("lifetime", time_schema("duration")),
            ("frame_locked", json!({ "type": "boolean" })),
            ("metadata", array(key_value)),
            ("arrows", unused.clone()),
            ("cubes", array(shaped("foxglove.CubePrimitive"))),
            ("spheres", array(shaped("foxglove.SpherePrimitive"))),
            ("cylinders", array(cylinder)),
            ("lines", array(line)),
            ("triangles", array(triangles)),
            ("texts", unused.clone()),
            ("models", unused.clone()),
        ],
    );
    let mut s = object(
        SCENE_SCHEMA,
        &[("deletions", unused), ("entities", array(entity))],
    );
    s["description"] = json!("An update to the entities displayed in a 3D scene");
    s
}

/// The JSON Schema of the `/clearance` messages.
pub fn clearance_schema() -> Value {
    let text = |d: &str| json!({ "type": "string", "description": d });
    let metres = |d: &str| json!({ "type": "number", "description": d });
    let mut s = object(
        CLEARANCE_SCHEMA,
        &[
            ("timestamp", time_schema("time")),
            ("t", metres("simulated time [s]")),
            (
                "min_clearance",
                metres("smallest clearance over the obstacles [m] (100 without obstacles)"),
            ),
            (
                "clearance",
                json!({
                    "type": "object",
                    "description": "each obstacle's clearance on the simulated bodies [m], by obstacle name",
                    "additionalProperties": { "type": "number" }
                }),
            ),
            (
                "tracking_error",
                metres("|desired - simulated end-effector position| [m]"),
            ),
            (
                "status",
                text("how the step's main QP ended (trace.csv's status; start at t = 0)"),
            ),
            (
                "safe_action",
                text("the step's safe action (none, track, avoid, relax, hold)"),
            ),
            (
                "contacts",
                text("touching pairs, ';'-separated (trace.csv's contacts)"),
            ),
        ],
    );
    s["description"] =
        json!("One simulated step of a clearance run, judged on the simulated bodies");
    s
}

// ---- the file -------------------------------------------------------------------------

enum McapFail {
    Io(std::io::Error),
    Encode(String),
}

impl From<::mcap::McapError> for McapFail {
    fn from(e: ::mcap::McapError) -> McapFail {
        match e {
            ::mcap::McapError::Io(e) => McapFail::Io(e),
            e => McapFail::Encode(e.to_string()),
        }
    }
}

fn write_mcap<W: Write + Seek>(
    w: W,
    p: &Playback,
    clearance: &[ClearanceMsg],
) -> Result<(), McapFail> {
    let mut out = ::mcap::WriteOptions::new()
        .compression(None)
        .library(concat!("clearance ", env!("CARGO_PKG_VERSION")))
        .create(w)?;
    let schema_bytes = |v: Value| serde_json::to_vec(&v).expect("a schema serializes");
    let scene_schema = out.add_schema(SCENE_SCHEMA, "jsonschema", &schema_bytes(scene_schema()))?;
    let clearance_schema = out.add_schema(
        CLEARANCE_SCHEMA,
        "jsonschema",
        &schema_bytes(clearance_schema()),
    )?;
    let none = BTreeMap::new();
    let scene_channel = out.add_channel(scene_schema, SCENE_TOPIC, "json", &none)?;
    let clearance_channel = out.add_channel(clearance_schema, CLEARANCE_TOPIC, "json", &none)?;
    let metadata = BTreeMap::from([
        ("world".to_string(), p.world.clone()),
        ("controller".to_string(), p.controller.clone()),
        ("safety_margin".to_string(), p.safety_margin.to_string()),
    ]);
    out.write_metadata(&::mcap::records::Metadata {
        name: "clearance".into(),
        metadata,
    })?;
    // Both channels in time order (a frame before the step row of the same time).
    let mut scenes = p.frames.iter().enumerate().peekable();
    let mut rows = clearance.iter().enumerate().peekable();
    loop {
        let scene_next = scenes.peek().map(|(_, f)| frame_log_time(f.t));
        let row_next = rows.peek().map(|(_, m)| m.log_time);
        let (channel_id, sequence, ns, data) = match (scene_next, row_next) {
            (None, None) => break,
            (Some(s), r) if r.is_none_or(|r| s <= r) => {
                let (k, f) = scenes.next().expect("peeked");
                (scene_channel, k, s, serde_json::to_vec(&scene(p, f, s)))
            }
            (_, Some(r)) => {
                let (k, m) = rows.next().expect("peeked");
                (clearance_channel, k, r, serde_json::to_vec(m))
            }
            (Some(_), None) => unreachable!("the first arm takes it"),
        };
        let data = data.map_err(|e| McapFail::Encode(e.to_string()))?;
        out.write_to_known_channel(
            &::mcap::records::MessageHeader {
                channel_id,
                sequence: sequence as u32,
                log_time: ns,
                publish_time: ns,
            },
            &data,
        )?;
    }
    out.finish()?;
    drop(out);
    Ok(())
}

/// The bytes of the MCAP file for `playback` (its frames also giving `/clearance`): what
/// [`export_run`] writes for a folder without trace.csv.
pub fn to_mcap(playback: &Playback) -> Result<Vec<u8>, ExportError> {
    let path = PathBuf::from(crate::run::PLAYBACK);
    check_playback(playback, &path)?;
    let clearance: Vec<ClearanceMsg> = playback
        .frames
        .iter()
        .map(|f| frame_message(playback, f))
        .collect();
    let mut buf = std::io::Cursor::new(Vec::new());
    write_mcap(&mut buf, playback, &clearance).map_err(|e| ExportError::Encode {
        path: PathBuf::from("(memory)"),
        message: match e {
            McapFail::Io(e) => e.to_string(),
            McapFail::Encode(m) => m,
        },
    })?;
    Ok(buf.into_inner())
}
