//! Reading a world file: overrides, parsing, every table's checks, and the check that
//! no obstacle starts inside the arm.

use super::ctx::Ctx;
use super::error::in_world_words;
use super::obstacles::{build_environment, build_obstacle};
use super::overrides::{apply_overrides, blame};
use super::raw::RawWorld;
use super::tables::{
    build_controller, build_judge, build_orientation, build_sensing, build_sim, build_task,
};
use super::{Expect, World, WorldError, start, stress};
use crate::physics::{
    MAX_DECOMPOSITION_TRIANGLES, Obstacle, convexify_meshes, too_large_to_decompose,
};
use crate::robot::{PackagePaths, Robot, UrdfOptions};
use crate::trajectory::Orientation;
use std::path::{Path, PathBuf};

impl World {
    /// Loads and validates a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        Self::load_with(path, &[])
    }

    /// Loads a world file with `key=value` overrides (`controller.scheme=none`).
    pub fn load_with(path: impl AsRef<Path>, sets: &[String]) -> Result<World, WorldError> {
        let file = path.as_ref().to_path_buf();
        let text = crate::input::read_text(&file, crate::input::MAX_WORLD_BYTES).map_err(|e| {
            WorldError::at(&file, "", None, format!("cannot read the world file: {e}"))
        })?;
        Self::from_str_with(&text, &file, sets)
    }

    /// Parses world text; `file` names it in errors and anchors relative paths.
    pub fn from_str_with(text: &str, file: &Path, sets: &[String]) -> Result<World, WorldError> {
        let file = file.to_path_buf();
        let owned;
        let (text, label) = if sets.is_empty() {
            (text, file.clone())
        } else {
            owned = apply_overrides(&file, text, sets)?;
            (
                owned.as_str(),
                PathBuf::from(format!("{} (with --set)", file.display())),
            )
        };
        let parsed = toml::from_str::<RawWorld>(text)
            .map_err(|e| {
                let span = e.span();
                let message = in_world_words(e.message(), text, span.as_ref());
                WorldError::at(&label, text, span, message)
            })
            .and_then(|raw| build(&Ctx { file: &label, text }, &file, raw));
        parsed.map_err(|e| blame(text, sets, e))
    }
}

/// The chain of `[robot] mjcf` (feature `mujoco`: MuJoCo's compiler reads it).
#[cfg(feature = "mujoco")]
fn mjcf_robot(
    _ctx: &Ctx,
    path: &Path,
    r: &super::raw::RawRobot,
) -> Result<Result<Robot, crate::robot::RobotError>, WorldError> {
    let options = crate::robot::MjcfOptions {
        base: r.base_link.as_ref().map(|s| s.get_ref().clone()),
        tip: r.tip_link.as_ref().map(|s| s.get_ref().clone()),
        velocity_limits: r.velocity_limits.as_ref().map(|v| v.get_ref().clone()),
    };
    Ok(Robot::from_mjcf_file(path, &options))
}

/// Without the feature an MJCF robot is refused, with how to get it.
#[cfg(not(feature = "mujoco"))]
fn mjcf_robot(
    ctx: &Ctx,
    _path: &Path,
    r: &super::raw::RawRobot,
) -> Result<Result<Robot, crate::robot::RobotError>, WorldError> {
    let span = r.mjcf.as_ref().map(|m| m.span()).unwrap_or_default();
    Err(ctx.err(
        span,
        "an MJCF robot needs MuJoCo's compiler: this build has no feature `mujoco`; expected urdf = \"FILE.urdf\", or a build with the feature (eval \"$(scripts/mujoco-setup.sh)\"; cargo build --release --features mujoco)",
    ))
}

fn build(ctx: &Ctx, file: &Path, raw: RawWorld) -> Result<World, WorldError> {
    let dir = file.parent().unwrap_or(Path::new("."));
    let r = raw.robot.get_ref();
    let (desc, key) = match (&r.urdf, &r.mjcf) {
        (Some(u), None) => (u, "urdf"),
        (None, Some(m)) => (m, "mjcf"),
        (Some(_), Some(m)) => {
            return Err(ctx.err(
                m.span(),
                "[robot] has both urdf and mjcf; expected one robot description",
            ));
        }
        (None, None) => {
            return Err(ctx.err(
                raw.robot.span(),
                "[robot] has no urdf; expected urdf = \"FILE.urdf\" (or mjcf = \"FILE.xml\")",
            ));
        }
    };
    let urdf_path = dir.join(desc.get_ref());
    if !urdf_path.is_file() {
        let what = if urdf_path.exists() {
            "not a file"
        } else {
            "no file"
        };
        let rule = if Path::new(desc.get_ref()).is_absolute() {
            String::new()
        } else {
            format!(
                ": {key} = '{}' is relative to the world file's folder ({}), not to the working folder",
                desc.get_ref(),
                if dir.as_os_str().is_empty() {
                    Path::new(".")
                } else {
                    dir
                }
                .display()
            )
        };
        return Err(ctx.err(
            desc.span(),
            format!("{what} at {}{rule}", urdf_path.display()),
        ));
    }
    match (key, &r.velocity_limits, &r.package_paths) {
        ("urdf", Some(v), _) => {
            return Err(ctx.err(
                v.span(),
                "velocity_limits is for an MJCF robot; a URDF's <limit velocity> gives them",
            ));
        }
        ("mjcf", None, _) => {
            return Err(ctx.err(
                desc.span(),
                "an MJCF gives no joint velocity limits; expected [robot] velocity_limits = [...] with one value [rad/s or m/s] per movable joint",
            ));
        }
        ("mjcf", _, Some(p)) => {
            return Err(ctx.err(
                p.span(),
                "package_paths is for a URDF's package:// meshes; an MJCF finds its meshes through its own meshdir",
            ));
        }
        _ => {}
    }
    let folders: Vec<PathBuf> = r
        .package_paths
        .as_ref()
        .map(|p| p.get_ref().iter().map(|f| dir.join(f)).collect())
        .unwrap_or_default();
    if let Some(p) = &r.package_paths
        && let Some(missing) = folders.iter().find(|f| !f.is_dir())
    {
        return Err(ctx.err(
            p.span(),
            format!(
                "package path '{}' is not a folder (package_paths are relative to the world file)",
                missing.display()
            ),
        ));
    }
    let options = UrdfOptions {
        base: r.base_link.as_ref().map(|s| s.get_ref().clone()),
        tip: r.tip_link.as_ref().map(|s| s.get_ref().clone()),
        packages: PackagePaths::with_env(folders),
    };
    let loaded = match key {
        "urdf" => Robot::from_urdf_file_with(&urdf_path, &options),
        _ => mjcf_robot(ctx, &urdf_path, r)?,
    };
    let mut robot = loaded.map_err(|e| {
        let span = match &e {
            crate::robot::RobotError::UnknownLink { name, .. } => [&r.base_link, &r.tip_link]
                .into_iter()
                .flatten()
                .find(|s| s.get_ref() == name)
                .map_or(desc.span(), |s| s.span()),
            _ => desc.span(),
        };
        ctx.err(span, e.to_string())
    })?;
    let decompose = r.convex_decomposition.unwrap_or(false);
    if decompose && let Some((link, mesh, n)) = too_large_to_decompose(&robot) {
        return Err(ctx.err(
            desc.span(),
            format!(
                "link '{link}': mesh '{mesh}' has {n} triangles; [robot] convex_decomposition takes meshes of at most {MAX_DECOMPOSITION_TRIANGLES} (its time grows with them): simplify the mesh or leave decomposition off (one convex hull per mesh)"
            ),
        ));
    }
    convexify_meshes(&mut robot, decompose);
    let q0 = r.initial_joints.get_ref().clone();
    if let Some(why) = start::joints_problem(&robot, &q0) {
        return Err(ctx.err(r.initial_joints.span(), why));
    }
    let task = build_task(ctx, &raw.task)?;
    let orientation = build_orientation(ctx, &raw.task, &task)?;
    let controller = build_controller(ctx, &raw, &robot, &q0)?;
    let sim = build_sim(ctx, &raw, &task)?;
    let sensing = build_sensing(ctx, &raw)?;
    let mut obstacles = Vec::new();
    for o in &raw.obstacle {
        let built = build_obstacle(ctx, dir, o)?;
        if let Some(why) = start::obstacle_name_taken(&obstacles, &built.name) {
            return Err(ctx.err(o.get_ref().name.span(), why));
        }
        obstacles.push(built);
    }
    let mut environment: Vec<Obstacle> = Vec::new();
    for e in &raw.environment {
        let built = build_environment(ctx, dir, e)?;
        let taken = obstacles
            .iter()
            .chain(&environment)
            .any(|o| o.name == built.name);
        if taken {
            return Err(ctx.err(
                e.get_ref().name.span(),
                format!(
                    "body name '{}' is used twice (obstacles and environment bodies share one set of names)",
                    built.name
                ),
            ));
        }
        environment.push(built);
    }
    let ignore = build_ignore(ctx, &raw, &robot, &obstacles, &environment)?;
    // No obstacle may start inside the arm (but through a pair left out of the judging),
    // nor the arm touching itself.
    let frames = robot.forward(&q0);
    let starts = obstacles
        .iter()
        .zip(raw.obstacle.iter().map(|o| o.get_ref().position.span()))
        .chain(
            environment
                .iter()
                .zip(raw.environment.iter().map(|e| e.get_ref().position.span())),
        );
    for (o, at) in starts {
        let skip = |li: usize| {
            ignore
                .iter()
                .any(|(l, b)| *b == o.name && robot.link_index(l) == Some(li))
        };
        if let Some(why) = start::obstacle_inside_problem_but(&robot, &frames, o, &skip) {
            return Err(ctx.err(at, why));
        }
    }
    if let Some(why) = start::self_touch_problem(&robot, &frames) {
        return Err(ctx.err(r.initial_joints.span(), why));
    }
    let expect = match &raw.expect {
        None => Expect::default(),
        Some(e) => Expect {
            collision_free: e.collision_free,
            max_tracking_error: e
                .max_tracking_error
                .as_ref()
                .map(|v| ctx.non_negative(v, "expect.max_tracking_error"))
                .transpose()?,
            min_clearance: e
                .min_clearance
                .as_ref()
                .map(|v| ctx.finite(v, "expect.min_clearance"))
                .transpose()?,
            min_environment_clearance: e
                .min_environment_clearance
                .as_ref()
                .map(|v| ctx.finite(v, "expect.min_environment_clearance"))
                .transpose()?,
            max_orientation_error: e
                .max_orientation_error
                .as_ref()
                .map(|v| ctx.non_negative(v, "expect.max_orientation_error [rad]"))
                .transpose()?,
            self_collision_free: e.self_collision_free,
            task_kept: e.task_kept,
        },
    };
    let judge = build_judge(ctx, &raw)?;
    if let (Some(e), Orientation::Free) = (&raw.expect, &orientation)
        && let Some(v) = &e.max_orientation_error
    {
        return Err(ctx.err(
            v.span(),
            "expect.max_orientation_error needs a task orientation (\"hold\" or one per waypoint); this task's orientation is free",
        ));
    }
    if let Some(why) = start::world_name_problem(raw.name.get_ref()) {
        return Err(ctx.err(raw.name.span(), why));
    }
    Ok(World {
        name: raw.name.into_inner(),
        description: raw.description,
        file: file.to_path_buf(),
        robot,
        initial_joints: q0,
        task,
        orientation,
        controller,
        sim,
        sensing,
        obstacles,
        environment,
        ignore,
        expect,
        judge,
        stress: raw
            .stress
            .as_ref()
            .map(|st| stress::build_stress(ctx, st))
            .transpose()?,
        source: ctx.text.to_string(),
    })
}

impl World {
    /// Clearance \[m\] of obstacle `o` (at its start) from the arm at the initial joint
    /// positions, with the link it is measured to (None for an arm without shapes).
    pub fn clearance_at_start(&self, o: &Obstacle) -> Option<(f64, usize)> {
        let frames = self.robot.forward(&self.initial_joints);
        start::clearance(&self.robot, &frames, o)
    }
}

/// `[judge] ignore`: each entry a [link, body] pair naming a link of the chain and an
/// obstacle or environment body of this world, each pair once.
fn build_ignore(
    ctx: &Ctx,
    raw: &RawWorld,
    robot: &Robot,
    obstacles: &[Obstacle],
    environment: &[Obstacle],
) -> Result<Vec<(String, String)>, WorldError> {
    let Some(list) = raw.judge.as_ref().and_then(|j| j.ignore.as_ref()) else {
        return Ok(Vec::new());
    };
    let links = || {
        robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let bodies = || {
        let names: Vec<&str> = obstacles
            .iter()
            .chain(environment)
            .map(|o| o.name.as_str())
            .collect();
        if names.is_empty() {
            "none: this world has no obstacle or environment body".to_string()
        } else {
            names.join(", ")
        }
    };
    let mut out: Vec<(String, String)> = Vec::new();
    for pair in list.get_ref() {
        let [link, body] = pair.get_ref().as_slice() else {
            return Err(ctx.err(
                pair.span(),
                format!(
                    "judge.ignore: each entry is a [link, body] pair of two names; this one has {}",
                    pair.get_ref().len()
                ),
            ));
        };
        if robot.link_index(link.get_ref()).is_none() {
            return Err(ctx.err(
                link.span(),
                format!(
                    "judge.ignore: unknown link '{}'; the chain's links are: {}",
                    link.get_ref(),
                    links()
                ),
            ));
        }
        if !obstacles
            .iter()
            .chain(environment)
            .any(|o| &o.name == body.get_ref())
        {
            return Err(ctx.err(
                body.span(),
                format!(
                    "judge.ignore: unknown body '{}'; the obstacles and environment bodies are: {}",
                    body.get_ref(),
                    bodies()
                ),
            ));
        }
        let p = (link.get_ref().clone(), body.get_ref().clone());
        if out.contains(&p) {
            return Err(ctx.err(
                pair.span(),
                format!("judge.ignore: the pair [{}, {}] is given twice", p.0, p.1),
            ));
        }
        out.push(p);
    }
    Ok(out)
}
