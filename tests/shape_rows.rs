//! One row per shape: every collision shape of a guarded link near an obstacle is its own
//! critical point, so a link of several shapes keeps the stop distance when its closest
//! shape changes between steps.

mod common;

use clearance::{Runner, run};
use common::world;
use std::collections::BTreeSet;

#[test]
fn the_panda_keeps_a_ball_at_the_stop_distance_from_every_shape_of_its_hand() {
    // worlds/panda_hand.toml: the hand is three hulls (hand, two fingers); the ball
    // crosses it at 0.1 m/s while the tool point is held. Stop distance 10 mm. With one
    // row per link, on its closest shape, this ball touched the hand (−5.7 mm in the
    // twin, measured on the code before this change); each shape with its own row holds
    // it at 10 mm.
    for engine in ["kinematic", "rapier"] {
        let w = world("panda_hand", &[&format!("sim.engine={engine}")]);
        let s = run(&w, None).unwrap();
        assert!(s.collision_free, "{engine}: {:?}", s.first_contact);
        assert!(
            s.min_clearance.overall >= 0.010 - 0.0005,
            "{engine}: {} m",
            s.min_clearance.overall
        );
        assert_eq!(s.rejected_answers, 0, "{engine}");
    }
    // The hand's shapes each produce rows, several at once on the way.
    let w = world("panda_hand", &["sim.engine=kinematic"]);
    let hand = w
        .robot
        .links
        .iter()
        .position(|l| l.name == "panda_hand")
        .unwrap();
    assert_eq!(w.robot.links[hand].shapes.len(), 3);
    let mut runner = Runner::new(&w);
    let (mut most, mut seen) = (0, BTreeSet::new());
    while !runner.finished() {
        let r = runner.step();
        let shapes: BTreeSet<usize> = r
            .command
            .critical_points
            .iter()
            .filter(|c| c.link == hand)
            .map(|c| c.shape)
            .collect();
        most = most.max(shapes.len());
        seen.extend(shapes);
    }
    assert!(
        most >= 2,
        "at most {most} of the hand's shapes had rows in one step"
    );
    assert_eq!(seen.len(), 3, "shapes with rows: {seen:?}");
}

#[test]
fn neo_example_scene_keeps_its_stop_distance_in_the_twin() {
    // worlds/neo_scene.toml, NEO's damper: stop distance 50 mm.
    let s = run(&world("neo_scene", &["sim.engine=kinematic"]), None).unwrap();
    assert!(s.collision_free, "{:?}", s.first_contact);
    assert!(
        s.min_clearance.overall >= 0.045,
        "{} m",
        s.min_clearance.overall
    );
}
