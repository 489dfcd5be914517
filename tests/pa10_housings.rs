//! The PA10's joint housings (S2, E1, W1) collide as they are drawn: each housing's
//! collision element is its visual element, read straight from the URDF, and an obstacle
//! just off a housing's end is measured against the housing at the distance set up here.

use clearance::physics::{Body, Engine, KinematicEngine, Obstacle, ObstacleShape};
use clearance::world::World;
use nalgebra::Point3;

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pa10.urdf");

#[test]
fn each_pa10_housing_collides_with_the_shape_it_is_drawn_with() {
    let robot = urdf_rs::read_file(URDF).unwrap();
    for link in robot
        .links
        .iter()
        .filter(|l| ["S2_link", "E1_link", "W1_link"].contains(&l.name.as_str()))
    {
        let drawn: Vec<_> = link
            .visual
            .iter()
            .map(|v| (format!("{:?}", v.geometry), format!("{:?}", v.origin)))
            .collect();
        let colliding: Vec<_> = link
            .collision
            .iter()
            .map(|c| (format!("{:?}", c.geometry), format!("{:?}", c.origin)))
            .collect();
        assert_eq!(drawn, colliding, "link {}", link.name);
    }
    for housing in ["S2_link", "E1_link", "W1_link"] {
        let l = robot.links.iter().find(|l| l.name == housing).unwrap();
        assert_eq!(l.collision.len(), 1, "{housing} has collision geometry");
    }
}

/// A 1 cm ball 5 mm off the end of a housing, on its joint axis, is 5 mm from the
/// housing (capsule half extent along the axis: segment/2 + radius).
#[test]
fn an_obstacle_beside_a_housing_is_measured_against_the_housing() {
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/paper_circle.toml"
    ))
    .unwrap();
    let f = w.robot.forward(&w.initial_joints);
    // (joint index, housing link, half extent along the axis [m]) from the URDF comment:
    // capsules as long as the cylinders they replace, 0.16 / 0.13 / 0.10 m.
    for (joint, name, half) in [
        (1, "S2_link", 0.08),
        (3, "E1_link", 0.065),
        (5, "W1_link", 0.05),
    ] {
        let link = w.robot.link_index(name).unwrap();
        for side in [1.0, -1.0] {
            let centre: Point3<f64> = f.origins[joint] + f.axes[joint] * side * (half + 0.015);
            let o = Obstacle {
                name: "probe".into(),
                shape: ObstacleShape::Ball { radius: 0.01 },
                position: centre,
                body: Body::Fixed,
                orientation: clearance::UnitQuaternion::identity(),
            };
            let e = KinematicEngine::new(&w.robot, &w.initial_joints, &[o], &w.sim);
            let m = e.measure(1.0).exact;
            let d = m
                .pairs
                .iter()
                .find(|p| p.link == link)
                .unwrap_or_else(|| panic!("{name} not measured"))
                .proximity
                .distance;
            assert!(
                (d - 0.005).abs() < 1e-9,
                "{name} side {side}: clearance {d}"
            );
        }
    }
}
