//! The `[stress]` table: how a base world becomes a distribution of scenarios.

use super::WorldError;
use super::ctx::Ctx;
use super::raw::{Numbers, RawStress, S};

named_enum! {
    /// How a generated obstacle moves.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum StressMotion("stress motion") {
        /// Kinematic, straight line through a random point of the arm (at its start pose).
        Crossing = "crossing",
        /// Kinematic circle about the vertical axis through the base.
        Orbit = "orbit",
        /// Kinematic sinusoidal oscillation about a spawn point.
        Oscillation = "oscillation",
        /// Dynamic body thrown (under the world's gravity) at a random point of the arm.
        Thrown = "thrown",
    }
}

named_enum! {
    /// A generated obstacle's shape kind.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum StressShape("stress shape") {
        /// Ball of the drawn radius.
        Ball = "ball",
        /// Capsule of the drawn radius, half height 1–2 radii.
        Capsule = "capsule",
        /// Cube of the drawn half extent.
        Cuboid = "cuboid",
    }
}

/// A validated `[stress]` table. Ranges are inclusive `[low, high]`.
#[derive(Debug, Clone, PartialEq)]
pub struct StressSpec {
    /// Seed of run 0; run k uses `seed + k`.
    pub seed: u64,
    /// Obstacles per scenario.
    pub obstacles: (usize, usize),
    /// Obstacle size \[m\] (radius or half extent).
    pub radius: (f64, f64),
    /// Obstacle speed [m/s] (peak speed for oscillations, launch speed for throws).
    pub speed: (f64, f64),
    /// Motion kinds drawn from.
    pub motions: Vec<StressMotion>,
    /// Shapes drawn from.
    pub shapes: Vec<StressShape>,
    /// Spawn shell: distance of a start point from the shoulder \[m\].
    pub spawn: (f64, f64),
    /// Mass of thrown bodies \[kg\].
    pub mass: (f64, f64),
    /// The drawn obstacles replace the world's own (`replace_obstacles = true`) instead
    /// of joining them; the environment stays.
    pub replace_obstacles: bool,
}

fn range(
    ctx: &Ctx,
    v: &S<Numbers<2>>,
    what: &str,
    positive: bool,
) -> Result<(f64, f64), WorldError> {
    let [lo, hi] = v.get_ref().0;
    let ok = lo.is_finite()
        && hi.is_finite()
        && hi <= super::ctx::MAX_INPUT_MAGNITUDE
        && lo <= hi
        && (lo > 0.0 || (!positive && lo >= 0.0));
    if ok {
        Ok((lo, hi))
    } else {
        let bound = if positive { "> 0" } else { "≥ 0" };
        Err(ctx.err(
            v.span(),
            format!(
                "stress.{what} = [{lo}, {hi}]; expected [low, high] with {bound} and low ≤ high"
            ),
        ))
    }
}

fn names<T: Copy>(
    ctx: &Ctx,
    v: &S<Vec<S<String>>>,
    what: &str,
    known: &[T],
    name: fn(T) -> &'static str,
) -> Result<Vec<T>, WorldError> {
    let list = known
        .iter()
        .map(|&k| name(k))
        .collect::<Vec<_>>()
        .join(", ");
    if v.get_ref().is_empty() {
        return Err(ctx.err(
            v.span(),
            format!("stress.{what} is empty; expected some of: {list}"),
        ));
    }
    v.get_ref()
        .iter()
        .map(|n| {
            known
                .iter()
                .copied()
                .find(|&k| name(k) == n.get_ref())
                .ok_or_else(|| {
                    ctx.err(
                        n.span(),
                        format!(
                            "unknown {what} entry '{}'; expected one of: {list}",
                            n.get_ref()
                        ),
                    )
                })
        })
        .collect()
}

pub(super) fn build_stress(ctx: &Ctx, raw: &S<RawStress>) -> Result<StressSpec, WorldError> {
    let r = raw.get_ref();
    let seed = match &r.seed {
        Some(s) if *s.get_ref() >= 0 => *s.get_ref() as u64,
        Some(s) => {
            return Err(ctx.err(
                s.span(),
                format!("stress.seed = {}; expected an integer ≥ 0", s.get_ref()),
            ));
        }
        None => 0,
    };
    let [lo, hi] = *r.obstacles.get_ref();
    if !(1 <= lo && lo <= hi && hi <= 200) {
        return Err(ctx.err(
            r.obstacles.span(),
            format!(
                "stress.obstacles = [{lo}, {hi}]; expected [low, high] with 1 ≤ low ≤ high ≤ 200"
            ),
        ));
    }
    let motions = names(
        ctx,
        &r.motions,
        "motions",
        &StressMotion::ALL,
        StressMotion::name,
    )?;
    let shapes = match &r.shapes {
        Some(v) => names(ctx, v, "shapes", &StressShape::ALL, StressShape::name)?,
        None => vec![StressShape::Ball],
    };
    Ok(StressSpec {
        seed,
        obstacles: (lo as usize, hi as usize),
        radius: range(ctx, &r.radius, "radius", true)?,
        speed: range(ctx, &r.speed, "speed", true)?,
        motions,
        shapes,
        spawn: range(ctx, &r.spawn, "spawn", true)?,
        mass: match &r.mass {
            Some(m) => range(ctx, m, "mass", true)?,
            None => (0.1, 1.0),
        },
        replace_obstacles: r.replace_obstacles.unwrap_or(false),
    })
}
