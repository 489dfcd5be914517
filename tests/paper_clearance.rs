//! Fig. 7's claim on the paper world, for both obstacles and every stay inside the
//! safety margin: once a clearance is inside the margin it does not fall (eq. 5 with
//! c > 0), from the first step and again from each re-entry; and each active
//! link–obstacle pair's |OC| grows at the rate eq. 5 asks, ρ dρ/dt ≥ c.
//!
//! What the trace shows (dt = 5 ms, margin 0.05 m): the arm starts inside the margin of
//! both obstacles (O1 at 39 mm, O2 at 8 mm). O1 leaves it after 0.66 s and from 7.1 s
//! hovers at the margin, leaving and re-entering it about a hundred times; O2 leaves it
//! after 4.8 s and re-enters it some twenty times from 7.4 s.

use clearance::Status;
use clearance::control::SafeAction;
use clearance::run::{Runner, run};
use clearance::world::World;

fn paper() -> World {
    World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/paper_circle.toml"
    ))
    .unwrap()
}

/// The clearance column of `obstacle` from the run's trace.csv, read with split(',').
fn clearance_column(w: &World, obstacle: &str) -> Vec<f64> {
    let mut buf = Vec::new();
    let s = run(w, Some(&mut buf)).unwrap();
    assert!(s.collision_free, "{:?}", s.first_contact);
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let name = format!("clearance_{obstacle}");
    let col = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no {name} in {header:?}"));
    lines
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect()
}

/// The maximal runs of consecutive steps inside the margin, as index ranges.
fn stays_inside(d: &[f64], margin: f64) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (k, &v) in d.iter().enumerate() {
        match (v < margin, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                out.push(s..k);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push(s..d.len());
    }
    out
}

/// Within each stay, the clearance never falls more than 2e-5 m below the highest value
/// of that stay so far (the tolerance of the O2 test in tests/physics.rs). Returns the
/// stays.
fn assert_no_shrink(obstacle: &str) -> Vec<std::ops::Range<usize>> {
    let w = paper();
    let margin = w.controller.params.safety_margin;
    let d = clearance_column(&w, obstacle);
    assert_eq!(d.len(), 2001, "t = 0 and 2000 steps");
    let stays = stays_inside(&d, margin);
    for stay in &stays {
        let mut highest = d[stay.start];
        for k in stay.clone() {
            assert!(
                d[k] >= highest - 2e-5,
                "{obstacle}: clearance fell from {highest} to {} at step {k} \
                 (inside the margin since step {})",
                d[k],
                stay.start
            );
            highest = highest.max(d[k]);
        }
    }
    stays
}

#[test]
fn o1_clearance_does_not_fall_inside_the_margin_on_any_stay() {
    let stays = assert_no_shrink("O1");
    // O1 is inside the margin from the start, leaves, and re-enters it many times
    assert_eq!(stays[0].start, 0, "O1 starts inside the margin: {stays:?}");
    assert!(
        stays.len() >= 10,
        "O1 re-enters the margin: only {} stays",
        stays.len()
    );
    assert!(
        stays[1].start > stays[0].end,
        "a re-entry after leaving: {stays:?}"
    );
}

#[test]
fn o2_clearance_does_not_fall_inside_the_margin_on_any_stay() {
    let stays = assert_no_shrink("O2");
    assert_eq!(stays[0].start, 0, "O2 starts inside the margin: {stays:?}");
    assert!(
        stays.len() >= 2,
        "O2 re-enters the margin: only {} stays",
        stays.len()
    );
}

#[test]
fn each_active_pair_grows_as_fast_as_eq5_asks() {
    // eq. 5: (C − O)ᵀ(ṙC − vO) ≥ c with C − O = ρ n, ρ = clearance + link radius, i.e.
    // d(ρ²/2)/dt ≥ c for each active link–obstacle pair (fixed obstacles, vO = 0).
    // Over one step: (ρ₁² − ρ₀²) / (2 dt) ≥ c, here to within 10 % (the motors follow
    // the commanded rates within a step, and C slides along the link).
    let w = paper();
    let p = w.controller.params;
    assert!(p.c > 0.0);
    let dt = w.sim.dt;
    let mut runner = Runner::new(&w);
    let mut checked = [0usize; 2];
    let mut lowest = [f64::INFINITY; 2];
    while !runner.finished() {
        let before: Vec<(usize, usize, f64)> = runner
            .truth()
            .exact
            .pairs
            .iter()
            .filter(|q| q.proximity.distance < p.safety_margin)
            .filter(|q| w.controller.links.contains(&q.link))
            .map(|q| (q.link, q.obstacle, q.proximity.distance + q.radius))
            .collect();
        let rec = runner.step();
        if rec.command.safe_action != SafeAction::None
            || rec.command.report.status != Status::Solved
        {
            continue;
        }
        let after = &runner.truth().exact.pairs;
        for (link, obstacle, rho0) in before {
            // a pair no longer reported has left the margin: it grew
            let Some(q) = after
                .iter()
                .find(|q| q.link == link && q.obstacle == obstacle)
            else {
                continue;
            };
            let rho1 = q.proximity.distance + q.radius;
            let rate = (rho1 * rho1 - rho0 * rho0) / (2.0 * dt);
            assert!(
                rate >= 0.9 * p.c,
                "t = {:.3} s, link {link}, obstacle {obstacle}: ρ dρ/dt = {rate:e} < c = {:e}",
                rec.time,
                p.c
            );
            checked[obstacle] += 1;
            lowest[obstacle] = lowest[obstacle].min(rate / p.c);
        }
    }
    eprintln!("steps checked per obstacle {checked:?}, lowest (ρ dρ/dt)/c {lowest:?}");
    assert!(
        checked[0] > 100 && checked[1] > 100,
        "active pairs checked per obstacle: {checked:?}"
    );
}
