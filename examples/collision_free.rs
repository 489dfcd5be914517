//! Asserting collision-freeness in your own tests: load a world, run it in physics, and
//! check the verdict the simulated bodies give. `cargo run --release --example
//! collision_free` prints it; `cargo test --release --example collision_free` runs the
//! tests below, which is how a crate depending on clearance would write them.

use clearance::verdict;
use std::error::Error;

/// The bundled world where a ball crosses the PA10's forearm at 0.1 m/s.
const CROSSING: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/crossing.toml");

fn main() -> Result<(), Box<dyn Error>> {
    for scheme in ["inequality", "none"] {
        let s = verdict(CROSSING, &[&format!("controller.scheme={scheme}")])?;
        match &s.first_contact {
            None => println!(
                "{scheme}: collision free, min clearance {:.2} mm",
                1e3 * s.min_clearance.overall
            ),
            Some(c) => println!(
                "{scheme}: {} touches {} at t = {:.3} s",
                c.link, c.obstacle, c.time
            ),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arm_lets_the_ball_pass_in_physics_and_in_the_ideal_twin() {
        for engine in ["rapier", "kinematic"] {
            let s = verdict(CROSSING, &[&format!("sim.engine={engine}")]).unwrap();
            assert!(s.collision_free, "{engine}: {:?}", s.first_contact);
            // The smooth rows hold the ball at the stop distance, d_m/5 = 10 mm.
            assert!(
                s.min_clearance.overall > 0.009,
                "{engine}: {:?}",
                s.min_clearance
            );
            assert!(s.max_tracking_error < 1e-3, "{engine}");
        }
    }

    #[test]
    fn without_avoidance_the_forearm_is_touched() {
        let s = verdict(CROSSING, &["controller.scheme=none"]).unwrap();
        assert!(!s.collision_free);
        let contact = s.first_contact.expect("a contact");
        assert_eq!(contact.obstacle, "crosser");
    }

    #[test]
    fn a_bad_override_is_the_worlds_error_naming_the_file_and_key() {
        let e = verdict(CROSSING, &["controller.shceme=none"]).unwrap_err();
        assert!(matches!(e, clearance::run::VerdictError::World(_)), "{e:?}");
        let text = e.to_string();
        assert!(
            text.contains("crossing.toml") && text.contains("`shceme`"),
            "{text}"
        );
    }
}
