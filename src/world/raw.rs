//! The world file as written (TOML via serde). Fields that need checks after parsing
//! keep their span so the error can point at them. Tagged tables (`type = ...`) are
//! parsed as plain structs and checked by hand: serde's internally tagged enums lose
//! the span.

use serde::Deserialize;
use toml::Spanned;

pub(super) type S<T> = Spanned<T>;

/// A `[link, body]` pair as written (its length checked by the loader, which points at it).
pub(super) type NamePair = Vec<S<String>>;

/// Exactly N numbers: serde's fixed-size arrays would silently take extra entries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Numbers<const N: usize>(pub [f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Numbers<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        <[f64; N]>::try_from(v.as_slice())
            .map(Numbers)
            .map_err(|_| {
                serde::de::Error::invalid_length(v.len(), &format!("exactly {N} numbers").as_str())
            })
    }
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a world file: tables [robot], [task] and optional [controller], [sim], [[obstacle]], [[environment]], [expect], [judge], [stress]"
)]
pub(super) struct RawWorld {
    pub name: S<String>,
    #[serde(default)]
    pub description: String,
    pub robot: S<RawRobot>,
    pub task: S<RawTask>,
    #[serde(default)]
    pub controller: Option<S<RawController>>,
    #[serde(default)]
    pub sim: Option<S<RawSim>>,
    #[serde(default)]
    pub obstacle: Vec<S<RawObstacle>>,
    #[serde(default)]
    pub environment: Vec<S<RawEnvironment>>,
    #[serde(default)]
    pub expect: Option<RawExpect>,
    #[serde(default)]
    pub stress: Option<S<RawStress>>,
    #[serde(default)]
    pub judge: Option<RawJudge>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a [stress] table")]
pub(super) struct RawStress {
    pub seed: Option<S<i64>>,
    pub obstacles: S<[i64; 2]>,
    pub radius: S<Numbers<2>>,
    pub speed: S<Numbers<2>>,
    pub motions: S<Vec<S<String>>>,
    #[serde(default)]
    pub shapes: Option<S<Vec<S<String>>>>,
    pub spawn: S<Numbers<2>>,
    #[serde(default)]
    pub mass: Option<S<Numbers<2>>>,
    /// The drawn obstacles replace the world's own instead of joining them.
    #[serde(default)]
    pub replace_obstacles: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a [robot] table with urdf (or mjcf) and initial_joints"
)]
pub(super) struct RawRobot {
    #[serde(default)]
    pub urdf: Option<S<String>>,
    /// An MJCF file instead of the URDF (feature `mujoco`: read by MuJoCo's compiler).
    #[serde(default)]
    pub mjcf: Option<S<String>>,
    /// One velocity limit per movable joint [rad/s or m/s]: an MJCF has none.
    #[serde(default)]
    pub velocity_limits: Option<S<Vec<f64>>>,
    #[serde(default)]
    pub base_link: Option<S<String>>,
    #[serde(default)]
    pub tip_link: Option<S<String>>,
    pub initial_joints: S<Vec<f64>>,
    /// Folders holding ROS packages, relative to the world file, for `package://` meshes.
    #[serde(default)]
    pub package_paths: Option<S<Vec<String>>>,
    /// Split each collision mesh into convex parts (V-HACD) instead of one hull.
    #[serde(default)]
    pub convex_decomposition: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a [task] table with type = \"circle\", \"line\", \"waypoints\" or \"hold\""
)]
pub(super) struct RawTask {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub radius: Option<S<f64>>,
    pub tilt_x: Option<S<f64>>,
    pub duration: Option<S<f64>>,
    pub to: Option<S<Numbers<3>>>,
    pub points: Option<S<Vec<Numbers<4>>>>,
    /// "free", "hold", or one [roll, pitch, yaw] per waypoint.
    pub orientation: Option<S<toml::Value>>,
    pub tolerance: Option<S<f64>>,
    pub orientation_tolerance: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a [controller] table")]
pub(super) struct RawController {
    pub scheme: Option<S<String>>,
    pub solver: Option<S<String>>,
    pub c: Option<S<f64>>,
    pub epsilon: Option<S<f64>>,
    pub safety_margin: Option<S<f64>>,
    pub feedback_gain: Option<S<f64>>,
    pub obstacle_velocity: Option<bool>,
    pub escape_speed: Option<S<f64>>,
    pub links: Option<S<Vec<String>>>,
    pub activation: Option<S<String>>,
    pub polish: Option<bool>,
    pub momentum: Option<bool>,
    pub self_collision: Option<bool>,
    pub damper_gain: Option<S<f64>>,
    pub stop_distance: Option<S<f64>>,
    pub influence_distance: Option<S<f64>>,
    pub max_task_speed: Option<S<f64>>,
    pub max_task_angular_speed: Option<S<f64>>,
    /// A list of numbers, one per joint, or "auto".
    pub max_joint_acceleration: Option<S<toml::Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a [sim] table")]
pub(super) struct RawSim {
    pub engine: Option<S<String>>,
    pub dt: Option<S<f64>>,
    pub substeps: Option<S<i64>>,
    pub gravity: Option<S<Numbers<3>>>,
    pub duration: Option<S<f64>>,
    pub latency_steps: Option<S<i64>>,
    pub distance_noise: Option<S<f64>>,
    pub velocity_noise: Option<S<f64>>,
    pub noise_seed: Option<S<i64>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a shape table such as { type = \"ball\", radius = 0.05 } (type: ball, cuboid, capsule, point or mesh)"
)]
pub(super) struct RawShape {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub radius: Option<S<f64>>,
    pub half_extents: Option<S<Numbers<3>>>,
    pub half_height: Option<S<f64>>,
    /// A mesh file (STL, OBJ, COLLADA), relative to the world file.
    pub file: Option<S<String>>,
    /// A mesh's scale per axis, in its own frame.
    pub scale: Option<S<Numbers<3>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a motion table such as { type = \"linear\", velocity = [0.0, 0.1, 0.0] } (type: linear, circle, sine or waypoints; crossing, orbit, oscillation and thrown are [stress] motions, not world motions)"
)]
pub(super) struct RawMotion {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub velocity: Option<S<Numbers<3>>>,
    pub center: Option<S<Numbers<3>>>,
    pub radius: Option<S<f64>>,
    pub period: Option<S<f64>>,
    pub axis: Option<S<Numbers<3>>>,
    pub amplitude: Option<S<Numbers<3>>>,
    pub points: Option<S<Vec<Numbers<4>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an [[obstacle]] table with name, shape and position"
)]
pub(super) struct RawObstacle {
    pub name: S<String>,
    pub shape: S<RawShape>,
    pub position: S<Numbers<3>>,
    #[serde(default)]
    pub body: Option<S<String>>,
    #[serde(default)]
    pub motion: Option<S<RawMotion>>,
    pub mass: Option<S<f64>>,
    pub velocity: Option<S<Numbers<3>>>,
    /// [roll, pitch, yaw] of the body frame [rad].
    pub orientation: Option<S<Numbers<3>>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "an [[environment]] table with name, shape and position"
)]
pub(super) struct RawEnvironment {
    pub name: S<String>,
    pub shape: S<RawShape>,
    pub position: S<Numbers<3>>,
    /// [roll, pitch, yaw] of the body frame [rad].
    pub orientation: Option<S<Numbers<3>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "an [expect] table")]
pub(super) struct RawExpect {
    pub collision_free: Option<bool>,
    pub max_tracking_error: Option<S<f64>>,
    pub min_clearance: Option<S<f64>>,
    pub min_environment_clearance: Option<S<f64>>,
    pub max_orientation_error: Option<S<f64>>,
    pub self_collision_free: Option<bool>,
    pub task_kept: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a [judge] table")]
pub(super) struct RawJudge {
    pub engaged_distance: Option<S<f64>>,
    /// [link, body] name pairs left out of the judging and of the avoidance rows.
    pub ignore: Option<S<Vec<S<NamePair>>>>,
}
