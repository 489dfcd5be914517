//! One seed → one scenario: the base world plus obstacles drawn from its `[stress]`
//! table, built from the parsed base world (no re-parsing per draw), and its world-file
//! text (so it can be written out and re-run alone).

// World errors carry their source snippet; they are built once per failure.
#![allow(clippy::result_large_err)]

use crate::physics::{Body, Obstacle, ObstacleShape};
use crate::trajectory::Motion;
use crate::world::{StressMotion, StressShape, StressSpec, World, WorldError};
use nalgebra::{Point3, Unit, Vector3};
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::path::Path;

/// What was drawn for one scenario: the figures the capability envelope is binned by.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioParams {
    /// Number of obstacles.
    pub obstacles: usize,
    /// Fastest obstacle speed [m/s].
    pub max_speed: f64,
    /// Largest obstacle size \[m\].
    pub max_radius: f64,
    /// Motion kind of each obstacle.
    pub motions: Vec<String>,
}

/// A generated scenario: the world, its text, and what was drawn.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The validated world.
    pub world: World,
    /// Its world-file text (no `[stress]` table; the URDF and package paths made
    /// absolute; [`Scenario::text_for`] gives them relative to where it is written).
    pub text: String,
    /// What was drawn.
    pub params: ScenarioParams,
}

/// Tries per obstacle before giving up (a draw that starts inside the arm is redrawn).
const TRIES: usize = 200;

fn draw(rng: &mut ChaCha8Rng, r: (f64, f64)) -> f64 {
    if r.1 > r.0 {
        rng.random_range(r.0..=r.1)
    } else {
        r.0
    }
}

fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

fn arr(v: &Vector3<f64>) -> toml::Value {
    toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect())
}

fn table(pairs: Vec<(&str, toml::Value)>) -> toml::Value {
    toml::Value::Table(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

/// A random point on the arm's links at its initial pose (on a segment between
/// consecutive link origins).
fn arm_point(base: &World, rng: &mut ChaCha8Rng) -> Point3<f64> {
    let f = base.robot.forward(&base.initial_joints);
    let origins: Vec<Point3<f64>> = f
        .links
        .iter()
        .map(|l| Point3::from(l.translation.vector))
        .collect();
    let segs: Vec<(Point3<f64>, Point3<f64>)> = origins
        .windows(2)
        .filter(|w| (w[1] - w[0]).norm() > 1e-6)
        .map(|w| (w[0], w[1]))
        .collect();
    match segs.len() {
        // a chain whose links all sit at one point: aim at it
        0 => origins[origins.len() - 1],
        n => {
            let (a, b) = segs[rng.random_range(0..n)];
            a + (b - a) * rng.random_range(0.0..1.0)
        }
    }
}

/// One drawn obstacle: its world-file table and what was drawn for it.
struct Drawn {
    /// As a world-file `[[obstacle]]` table.
    table: toml::Value,
    /// As the engines take it.
    obstacle: Obstacle,
    speed: f64,
    size: f64,
    kind: StressMotion,
}

/// `name_seedN`, the base name shortened so the whole stays a plain name (≤ 64
/// characters; world names are ASCII).
fn seeded_name(name: &str, seed: u64) -> String {
    let suffix = format!("_seed{seed}");
    let keep = name.len().min(64 - suffix.len());
    format!("{}{suffix}", &name[..keep])
}

/// The shoulder: the origin of link 2 (the base column's top), or the chain's last link
/// for a shorter chain.
fn shoulder_of(links: &[nalgebra::Isometry3<f64>]) -> Point3<f64> {
    let l = links
        .get(2)
        .or(links.last())
        .expect("a chain has a base link");
    Point3::from(l.translation.vector)
}

/// Draws obstacle `k`.
fn obstacle(base: &World, spec: &StressSpec, rng: &mut ChaCha8Rng, k: usize) -> Drawn {
    let shoulder = shoulder_of(&base.robot.forward(&base.initial_joints).links);
    let size = draw(rng, spec.radius);
    let (shape, typed_shape) = match spec
        .shapes
        .choose(rng)
        .copied()
        .unwrap_or(StressShape::Ball)
    {
        StressShape::Ball => (
            table(vec![("type", "ball".into()), ("radius", size.into())]),
            ObstacleShape::Ball { radius: size },
        ),
        StressShape::Capsule => {
            let half_height = size * rng.random_range(1.0..2.0);
            (
                table(vec![
                    ("type", "capsule".into()),
                    ("radius", size.into()),
                    ("half_height", half_height.into()),
                ]),
                ObstacleShape::Capsule {
                    half_height,
                    radius: size,
                },
            )
        }
        StressShape::Cuboid => (
            table(vec![
                ("type", "cuboid".into()),
                ("half_extents", arr(&Vector3::repeat(size))),
            ]),
            ObstacleShape::Cuboid {
                half_extents: Vector3::repeat(size),
            },
        ),
    };
    let speed = draw(rng, spec.speed);
    let kind = *spec.motions.choose(rng).expect("validated non-empty");
    let duration = base.sim.duration;
    let spawn = |rng: &mut ChaCha8Rng| {
        let mut d = unit(rng);
        d.z = d.z.abs();
        shoulder + d * draw(rng, spec.spawn)
    };
    // A name the base world's own bodies do not use.
    let name = (0..)
        .map(|n| {
            if n == 0 {
                format!("s{k}")
            } else {
                format!("s{k}_{n}")
            }
        })
        .find(|c| base.bodies().iter().all(|o| &o.name != c))
        .expect("a free name");
    let mut o: Vec<(&str, toml::Value)> = vec![("name", name.clone().into()), ("shape", shape)];
    let (position, body) = match kind {
        StressMotion::Crossing => {
            let target = arm_point(base, rng);
            let dir = unit(rng);
            let t_cross = duration * rng.random_range(0.3..0.7);
            let start = target - dir * speed * t_cross;
            o.push(("position", arr(&start.coords)));
            o.push(("body", "kinematic".into()));
            o.push((
                "motion",
                table(vec![
                    ("type", "linear".into()),
                    ("velocity", arr(&(dir * speed))),
                ]),
            ));
            (
                start,
                Body::Kinematic(Motion::Linear {
                    velocity: dir * speed,
                }),
            )
        }
        StressMotion::Orbit => {
            let radius = draw(rng, spec.spawn);
            let height = shoulder.z + rng.random_range(-0.2..0.6);
            let phi = rng.random_range(0.0..TAU);
            let center = Vector3::new(0.0, 0.0, height);
            let start = center + Vector3::new(phi.cos(), phi.sin(), 0.0) * radius;
            let sense = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            let period = TAU * radius / speed;
            let axis = Vector3::new(0.0, 0.0, sense);
            o.push(("position", arr(&start)));
            o.push(("body", "kinematic".into()));
            o.push((
                "motion",
                table(vec![
                    ("type", "circle".into()),
                    ("center", arr(&center)),
                    ("radius", radius.into()),
                    ("period", period.into()),
                    ("axis", arr(&axis)),
                ]),
            ));
            let start = Point3::from(start);
            let motion = Motion::orbit(
                Point3::from(center),
                radius,
                period,
                Unit::new_normalize(axis),
                &start,
            );
            (start, Body::Kinematic(motion))
        }
        StressMotion::Oscillation => {
            let start = spawn(rng);
            let amplitude = rng.random_range(0.05..0.2);
            let swing = unit(rng) * amplitude;
            let period = TAU * amplitude / speed;
            o.push(("position", arr(&start.coords)));
            o.push(("body", "kinematic".into()));
            o.push((
                "motion",
                table(vec![
                    ("type", "sine".into()),
                    ("amplitude", arr(&swing)),
                    ("period", period.into()),
                ]),
            ));
            (
                start,
                Body::Kinematic(Motion::Sine {
                    amplitude: swing,
                    period,
                }),
            )
        }
        StressMotion::Thrown => {
            let start = spawn(rng);
            let target = arm_point(base, rng);
            let flight = ((target - start).norm() / speed).max(0.05);
            let v = (target - start) / flight - base.sim.gravity * (0.5 * flight);
            let mass = draw(rng, spec.mass);
            o.push(("position", arr(&start.coords)));
            o.push(("body", "dynamic".into()));
            o.push(("mass", mass.into()));
            o.push(("velocity", arr(&v)));
            (start, Body::Dynamic { mass, velocity: v })
        }
    };
    Drawn {
        table: table(o),
        obstacle: Obstacle::new(name, typed_shape, position, body),
        speed,
        size,
        kind,
    }
}

/// Clearance kept from the base column (base to shoulder), which no joint can move out
/// of an obstacle's way [m].
pub(crate) const COLUMN_CLEARANCE: f64 = 0.15;

/// True when obstacle `o`'s prescribed path (kinematic) or ballistic flight (dynamic,
/// ignoring contacts) stays [`COLUMN_CLEARANCE`] + its size away from the base column.
fn clears_column(w: &World, o: &Obstacle, size: f64) -> bool {
    let f = w.robot.forward(&w.initial_joints);
    let top = shoulder_of(&f.links).coords;
    (0..=100).all(|k| {
        let t = w.sim.duration * k as f64 / 100.0;
        let p = match &o.body {
            Body::Fixed => o.position,
            Body::Kinematic(m) => m.at(&o.position, t).0,
            Body::Dynamic { velocity, .. } => {
                o.position + velocity * t + w.sim.gravity * (0.5 * t * t)
            }
        };
        let h = p.z.clamp(top.z.min(0.0), top.z.max(0.0));
        let closest = Vector3::new(top.x * h / top.z.max(1e-9), top.y * h / top.z.max(1e-9), h);
        (p.coords - closest).norm() > COLUMN_CLEARANCE + 2.0 * size
    })
}

/// True when `o` starts farther from the arm than the safety margin (the scheme cannot
/// act on a point that is already too close when the run starts; farther than the
/// margin is also outside the arm, which the world loader requires).
fn starts_outside_margin(w: &World, o: &Obstacle) -> bool {
    let margin = w.controller.params.safety_margin;
    w.clearance_at_start(o).is_none_or(|(d, _)| d > margin)
}

/// The scenario of `seed`. Errors only if the base world cannot be extended (an
/// obstacle that starts inside the arm after `TRIES` (200) draws).
pub fn scenario(base: &World, spec: &StressSpec, seed: u64) -> Result<Scenario, WorldError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let fail = |msg: String| WorldError::at(&base.file, &base.source, None, msg);
    let mut root: toml::Table =
        toml::from_str(&base.source).map_err(|e| fail(e.message().to_string()))?;
    root.remove("stress");
    if let Some(toml::Value::Table(robot)) = root.get_mut("robot") {
        super::emit::absolute_paths(robot, base.file.parent().unwrap_or(Path::new(".")));
    }
    if let Some(toml::Value::String(n)) = root.get("name") {
        let n = seeded_name(n, seed);
        root.insert("name".into(), n.into());
    }
    let count = rng.random_range(spec.obstacles.0..=spec.obstacles.1);
    let mut list = match root.remove("obstacle") {
        Some(toml::Value::Array(a)) if !spec.replace_obstacles => a,
        _ => Vec::new(),
    };
    if let Some(toml::Value::Array(envs)) = root.get_mut("environment") {
        for e in envs {
            super::emit::absolute_mesh_path(e, base.file.parent().unwrap_or(Path::new(".")));
        }
    }
    for o in &mut list {
        super::emit::absolute_mesh_path(o, base.file.parent().unwrap_or(Path::new(".")));
    }
    let mut world = base.clone();
    if spec.replace_obstacles {
        // Pairs naming a replaced obstacle go with it.
        world.obstacles.clear();
        world
            .ignore
            .retain(|(_, b)| base.environment.iter().any(|e| &e.name == b));
        if let Some(toml::Value::Table(judge)) = root.get_mut("judge")
            && let Some(toml::Value::Array(pairs)) = judge.get_mut("ignore")
        {
            pairs.retain(|p| {
                p.as_array()
                    .and_then(|p| p.get(1))
                    .and_then(|b| b.as_str())
                    .is_some_and(|b| base.environment.iter().any(|e| e.name == b))
            });
        }
    }
    let mut params = ScenarioParams {
        obstacles: count,
        max_speed: 0.0,
        max_radius: 0.0,
        motions: Vec::new(),
    };
    let mut obstacles = world.obstacles.clone();
    for k in 0..count {
        let mut placed = false;
        for _ in 0..TRIES {
            let d = obstacle(base, spec, &mut rng, k);
            if clears_column(base, &d.obstacle, d.size) && starts_outside_margin(base, &d.obstacle)
            {
                list.push(d.table);
                obstacles.push(d.obstacle);
                params.max_speed = params.max_speed.max(d.speed);
                params.max_radius = params.max_radius.max(d.size);
                params.motions.push(format!("{:?}", d.kind).to_lowercase());
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(fail(format!(
                "seed {seed}: obstacle {k} started inside the arm in {TRIES} draws; widen stress.spawn"
            )));
        }
    }
    root.insert("obstacle".into(), toml::Value::Array(list));
    // Sensing noise is drawn from the run's own seed (kept within TOML's integers).
    let noise_seed = seed & i64::MAX as u64;
    let noisy = base.sensing.distance_noise > 0.0 || base.sensing.velocity_noise > 0.0;
    if noisy {
        let sim = root
            .entry("sim")
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(sim) = sim {
            sim.insert("noise_seed".into(), toml::Value::Integer(noise_seed as i64));
        }
    }
    let text = toml::to_string(&root).expect("a table serializes");
    world.sensing.seed = noise_seed;
    world.name = seeded_name(&base.name, seed);
    world.obstacles = obstacles;
    world.stress = None;
    world.source = text.clone();
    Ok(Scenario {
        world,
        text,
        params,
    })
}
