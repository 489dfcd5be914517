//! The engines that move the bodies — Rapier, and the ideal kinematic twin — behind one
//! [`Engine`] trait, with the scene's shapes and the signed distances both measure on.

mod broad_phase;
mod convert;
mod distance;
mod engine;
mod exact_distance;
mod kinematic;
mod mass;
#[cfg(feature = "mujoco")]
mod mjcf;
#[cfg(feature = "mujoco")]
mod mujoco;
mod obstacle;
mod rapier;
mod self_distance;
mod shapes;
mod spec;
mod truth;

pub use distance::{clearances, closest_links, measure_pairs, proximity, touches_of};
pub use engine::{Engine, build_engine};
pub use kinematic::KinematicEngine;
#[cfg(feature = "mujoco")]
pub use mujoco::MujocoEngine;
pub use obstacle::{Body, Obstacle, ObstacleShape, POINT_RADIUS, SteerError};
pub use rapier::RapierEngine;
pub use self_distance::{
    measure_arm, measure_self, reference_pose, self_collision_pairs, self_touches_of,
};
pub use shapes::{
    BodyShape, MAX_DECOMPOSITION_TRIANGLES, PlacedShape, SceneShapes, convexify_meshes,
    link_radius, link_shape, mesh_hull, obstacle_shape, shape_label, too_large_to_decompose,
};
pub use spec::{EngineKind, SimSpec};
pub use truth::{SelfTouch, Touch, Truth};

pub(crate) use convert::from_vec;
