//! A world built in code, without a world file: the PA10 draws a line while a box
//! slides across its path, on both engines. `cargo run --release --example world_in_code`.

use clearance::{
    Body, EngineKind, Motion, Obstacle, ObstacleShape, Point3, Robot, Summary, Task, Vector3,
    World, run,
};
use std::error::Error;

/// The world: every setting not named here has its world-file default.
fn world(engine: EngineKind) -> Result<World, Box<dyn Error>> {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pa10.urdf");
    let robot = Robot::from_urdf_file(urdf, None, Some("tool"))?;
    let q0 = [0.0, -0.785, 0.0, 1.571, 0.0, -0.785, 0.0];
    let start = robot.end_effector(&q0);
    let task = Task::Line {
        to: start + Vector3::new(0.0, 0.1, -0.05),
        duration: 6.0,
    };
    let mut w = World::new("line_past_a_box", robot, &q0, task)?.with_obstacle(Obstacle {
        name: "box".into(),
        shape: ObstacleShape::Cuboid {
            half_extents: Vector3::new(0.04, 0.04, 0.04),
        },
        position: Point3::new(-0.235, -0.5, 0.81),
        body: Body::Kinematic(Motion::Linear {
            velocity: Vector3::new(0.0, 0.1, 0.0),
        }),
        orientation: clearance::UnitQuaternion::identity(),
    })?;
    w.sim.dt = 0.005;
    w.sim.engine = engine;
    w.controller.params.safety_margin = 0.05;
    Ok(w)
}

fn main() -> Result<(), Box<dyn Error>> {
    for engine in EngineKind::built() {
        let s: Summary = run(&world(engine)?, None)?;
        println!(
            "{engine}: collision free {}, min clearance {:.2} mm, max tracking error {:.3} mm",
            s.collision_free,
            1e3 * s.min_clearance.overall,
            1e3 * s.max_tracking_error
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_box_comes_within_the_margin_and_is_avoided_on_both_engines() {
        for engine in EngineKind::built() {
            let w = world(engine).unwrap();
            let s = run(&w, None).unwrap();
            assert!(s.collision_free, "{engine}: {:?}", s.first_contact);
            let m = s.min_clearance.overall;
            assert!(
                m > 0.0 && m < 0.05,
                "{engine}: the box never came near ({m} m)"
            );
        }
        // The box is on a collision course: without avoidance it touches the arm.
        let mut w = world(EngineKind::Kinematic).unwrap();
        w.controller.scheme = clearance::Scheme::None;
        assert!(!run(&w, None).unwrap().collision_free);
    }

    #[test]
    fn a_box_inside_the_arm_is_refused() {
        let w = world(EngineKind::Kinematic).unwrap();
        let tool = w.robot.end_effector(&w.initial_joints);
        let e = w
            .with_obstacle(Obstacle {
                name: "inside".into(),
                shape: ObstacleShape::Ball { radius: 0.01 },
                position: tool,
                body: Body::Fixed,
                orientation: clearance::UnitQuaternion::identity(),
            })
            .unwrap_err();
        assert!(e.message.contains("starts inside link"), "{}", e.message);
        // A dynamic body needs a mass > 0; a task needs a duration > 0.
        let w = world(EngineKind::Kinematic).unwrap();
        let e = w
            .with_obstacle(Obstacle {
                name: "massless".into(),
                shape: ObstacleShape::Ball { radius: 0.05 },
                position: Point3::new(1.0, 1.0, 1.0),
                body: Body::Dynamic {
                    mass: 0.0,
                    velocity: Vector3::zeros(),
                },
                orientation: clearance::UnitQuaternion::identity(),
            })
            .unwrap_err();
        assert!(
            e.message.contains("mass must be a finite number > 0"),
            "{}",
            e.message
        );
        // Two obstacles may not share a name (it names their trace columns).
        let w = world(EngineKind::Kinematic).unwrap();
        let twin = w.obstacles[0].clone();
        let e = w.with_obstacle(twin).unwrap_err();
        assert!(
            e.message.contains("obstacle name 'box' is used twice"),
            "{}",
            e.message
        );
        let robot = Robot::from_urdf_file(
            concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/pa10.urdf"),
            None,
            Some("tool"),
        )
        .unwrap();
        let q0 = [0.0, -0.785, 0.0, 1.571, 0.0, -0.785, 0.0];
        let e = World::new("instant", robot, &q0, Task::Hold { duration: 0.0 }).unwrap_err();
        assert!(
            e.message.contains("expected more than 0 s"),
            "{}",
            e.message
        );
    }
}
