//! The Python module `clearance._clearance`: worlds loaded with overrides, whole runs
//! (optionally with a Python controller in the loop), and a run stepped from Python.
//! The Python package `clearance` (python/clearance/__init__.py) wraps it.

use clearance::control::{Controller, Proximity, RateCommand, Sensed};
use clearance::run::{
    EventLog, LOCK_FILE, Moment, Observer, RatesError, Runner, Summary, TRACE, TraceWriter,
    rates_problem, run_into, run_with,
};
use clearance::scheme::JointRateBounds;
use clearance::stress::{self, RunRecord, SeedPlan, Shard, SweepIdentity, VariantWorldError};
use clearance::{Goal, World};
use nalgebra::{Isometry3, Point3, Vector3};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{
    PyException, PyIndexError, PyKeyError, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

// As the command line's: the sweeps and runs allocate per step.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

create_exception!(
    _clearance,
    WorldError,
    PyException,
    "A world file (or an override) is wrong: the message names the file, the line and \
     column, and what was expected, as the command line prints it."
);

/// A loaded world: the robot, obstacles, task, controller and simulation settings.
#[pyclass(name = "World", frozen, module = "clearance._clearance")]
struct PyWorld {
    inner: Arc<World>,
    /// The file it was loaded from and the overrides it was loaded with (a sweep
    /// re-loads it per variant, as the command line does).
    path: PathBuf,
    sets: Vec<String>,
}

fn world_error(e: clearance::WorldError) -> PyErr {
    let err = WorldError::new_err(e.to_string());
    Python::attach(|py| {
        let v = err.value(py);
        let _ = v.setattr("location", e.location.clone());
        let _ = v.setattr("detail", e.message.clone());
    });
    err
}

/// Loads the world file at `path` with `sets` (`key.path=value`, as `--set` takes them).
#[pyfunction]
#[pyo3(signature = (path, sets=Vec::new()))]
fn load(py: Python<'_>, path: PathBuf, sets: Vec<String>) -> PyResult<PyWorld> {
    let w = py
        .detach(|| World::load_with(&path, &sets).map_err(Box::new))
        .map_err(|e| world_error(*e))?;
    Ok(PyWorld {
        inner: Arc::new(w),
        path,
        sets,
    })
}

/// A chain link named by its index or its name.
fn link_index(w: &World, link: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(i) = link.extract::<usize>() {
        if i < w.robot.links.len() {
            return Ok(i);
        }
        return Err(PyIndexError::new_err(format!(
            "link {i}: the chain has {} links (0 to {})",
            w.robot.links.len(),
            w.robot.links.len() - 1
        )));
    }
    let name: String = link.extract()?;
    w.robot
        .links
        .iter()
        .position(|l| l.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = w.robot.links.iter().map(|l| l.name.as_str()).collect();
            PyKeyError::new_err(format!(
                "no link named {name:?}; the links: {}",
                names.join(", ")
            ))
        })
}

/// A float array of shape (n,) from anything numpy reads as one; `what` names it in errors.
/// An obstacle named by its index or its name.
fn obstacle_index(w: &World, obstacle: &Bound<'_, PyAny>) -> PyResult<usize> {
    let count = w.obstacles.len();
    if let Ok(i) = obstacle.extract::<i64>() {
        if let Ok(k) = usize::try_from(i)
            && k < count
        {
            return Ok(k);
        }
        return Err(PyIndexError::new_err(format!(
            "obstacle {i}: the world has {count} obstacles (0 to {})",
            count.saturating_sub(1)
        )));
    }
    let name: String = obstacle.extract()?;
    w.obstacles
        .iter()
        .position(|o| o.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = w.obstacles.iter().map(|o| o.name.as_str()).collect();
            PyKeyError::new_err(format!(
                "no obstacle named {name:?}; the obstacles: {}",
                names.join(", ")
            ))
        })
}

/// A Python value as a 1-D float64 array's values; `noun` names its entries in the
/// error for another shape ("expected a 1-D array of {n} {noun}").
fn array1(x: &Bound<'_, PyAny>, n: usize, noun: &str, what: &str) -> PyResult<Vec<f64>> {
    let np = x.py().import("numpy")?;
    let kw = PyDict::new(x.py());
    kw.set_item("dtype", np.getattr("float64")?)?;
    let a = np
        .call_method("asarray", (x,), Some(&kw))
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if shape.len() != 1 {
        return Err(PyValueError::new_err(format!(
            "{what}: expected a 1-D array of {n} {noun}, got an array of shape {shape:?}"
        )));
    }
    let arr: PyReadonlyArray1<'_, f64> = a.extract()?;
    Ok(arr.as_array().to_vec())
}

fn vector(_py: Python<'_>, x: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<f64>> {
    let v = array1(x, n, "numbers", what)?;
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "{what}: expected {n} numbers, got {}",
            v.len()
        )));
    }
    Ok(v)
}

fn rates_error(e: RatesError) -> PyErr {
    match e {
        RatesError::Finished { .. } => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// Joint rates from a Python value, checked as [`Runner::step_with`] checks them.
fn rates_of(_py: Python<'_>, x: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<f64>> {
    let v = array1(x, n, "joint rates", what)?;
    match rates_problem(&v, n) {
        Some(e) => Err(PyValueError::new_err(format!("{what}: {e}"))),
        None => Ok(v),
    }
}

fn positions<'py>(py: Python<'py>, poses: &[Isometry3<f64>]) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = poses
        .iter()
        .map(|p| p.translation.vector.iter().copied().collect())
        .collect();
    array2(py, rows, 3)
}

fn rotations<'py>(py: Python<'py>, poses: &[Isometry3<f64>]) -> Bound<'py, PyArray3<f64>> {
    let mut flat = Vec::with_capacity(poses.len() * 9);
    for p in poses {
        let r = p.rotation.to_rotation_matrix();
        for i in 0..3 {
            for j in 0..3 {
                flat.push(r[(i, j)]);
            }
        }
    }
    PyArray1::from_vec(py, flat)
        .reshape([poses.len(), 3, 3])
        .expect("9 numbers a pose")
}

fn array2<'py>(py: Python<'py>, rows: Vec<Vec<f64>>, cols: usize) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    PyArray1::from_vec(py, flat)
        .reshape([n, cols])
        .expect("rows of equal length")
}

fn vec1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

fn ints<'py>(py: Python<'py>, v: Vec<usize>) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, v.into_iter().map(|i| i as i64).collect())
}

/// The columns every measured pair has, one entry per pair: distance, the witness points
/// on each surface, the normal and the first shape's radius.
fn set_proximities<'a, 'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    pairs: impl Iterator<Item = (&'a Proximity, f64)>,
) -> PyResult<()> {
    let (prox, radius): (Vec<&Proximity>, Vec<f64>) = pairs.unzip();
    d.set_item(
        "distance",
        vec1(py, prox.iter().map(|p| p.distance).collect()),
    )?;
    d.set_item(
        "point1",
        array2(py, prox.iter().map(|p| p3(&p.point1)).collect(), 3),
    )?;
    d.set_item(
        "point2",
        array2(py, prox.iter().map(|p| p3(&p.point2)).collect(), 3),
    )?;
    d.set_item(
        "normal",
        array2(
            py,
            prox.iter()
                .map(|p| p.normal.iter().copied().collect())
                .collect(),
            3,
        ),
    )?;
    d.set_item("radius", vec1(py, radius))
}

fn p3(p: &Point3<f64>) -> Vec<f64> {
    p.iter().copied().collect()
}

/// The sensed snapshot as a dict of numpy arrays (what a controller sees).
fn measurement<'py>(py: Python<'py>, m: &Sensed) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", m.time)?;
    d.set_item("joint_positions", vec1(py, m.joint_positions.clone()))?;
    d.set_item("joint_rates", vec1(py, m.joint_rates.clone()))?;
    d.set_item("link_positions", positions(py, &m.link_poses))?;
    d.set_item("link_rotations", rotations(py, &m.link_poses))?;
    d.set_item("obstacle_positions", positions(py, &m.obstacle_poses))?;
    d.set_item("obstacle_rotations", rotations(py, &m.obstacle_poses))?;
    d.set_item("range", m.range)?;
    let pairs = PyDict::new(py);
    let ps = &m.pairs;
    pairs.set_item("link", ints(py, ps.iter().map(|p| p.link).collect()))?;
    pairs.set_item("shape", ints(py, ps.iter().map(|p| p.shape).collect()))?;
    pairs.set_item(
        "obstacle",
        ints(py, ps.iter().map(|p| p.obstacle).collect()),
    )?;
    set_proximities(py, &pairs, ps.iter().map(|p| (&p.proximity, p.radius)))?;
    pairs.set_item(
        "obstacle_velocity",
        array2(
            py,
            ps.iter()
                .map(|p| p.obstacle_velocity.iter().copied().collect())
                .collect(),
            3,
        ),
    )?;
    d.set_item("pairs", pairs)?;
    let selfs = PyDict::new(py);
    let ss = &m.self_pairs;
    selfs.set_item("link", ints(py, ss.iter().map(|p| p.link).collect()))?;
    selfs.set_item("shape", ints(py, ss.iter().map(|p| p.shape).collect()))?;
    selfs.set_item("other", ints(py, ss.iter().map(|p| p.other).collect()))?;
    selfs.set_item(
        "other_shape",
        ints(py, ss.iter().map(|p| p.other_shape).collect()),
    )?;
    set_proximities(py, &selfs, ss.iter().map(|p| (&p.proximity, p.radius)))?;
    d.set_item("self_pairs", selfs)?;
    Ok(d)
}

/// The task's goal as a dict: position, velocity and (when not free) orientation.
fn goal_dict<'py>(py: Python<'py>, g: &Goal) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("position", vec1(py, p3(&g.position)))?;
    d.set_item("velocity", vec1(py, g.velocity.iter().copied().collect()))?;
    match &g.orientation {
        None => d.set_item("orientation", py.None())?,
        Some((r, w)) => {
            let o = PyDict::new(py);
            let pose = Isometry3::from_parts(nalgebra::Translation3::identity(), *r);
            o.set_item("rotation", rotations(py, &[pose]).get_item(0)?)?;
            o.set_item("angular_velocity", vec1(py, w.iter().copied().collect()))?;
            d.set_item("orientation", o)?;
        }
    }
    Ok(d)
}

fn jacobian<'py>(
    py: Python<'py>,
    w: &World,
    q: &[f64],
    link: usize,
    point: Option<Vec<f64>>,
) -> Bound<'py, PyArray2<f64>> {
    let frames = w.robot.forward(q);
    let p = match point {
        Some(p) => Point3::new(p[0], p[1], p[2]),
        None => frames.link_origin(link),
    };
    let j = frames.point_jacobian(link, &p);
    let rows = (0..3)
        .map(|r| (0..j.ncols()).map(|c| j[(r, c)]).collect())
        .collect();
    array2(py, rows, j.ncols())
}

fn bounds<'py>(py: Python<'py>, w: &World, q: &[f64]) -> Bounds<'py> {
    let b = JointRateBounds::with_positions(&w.robot.limits(), q, w.sim.dt);
    (vec1(py, b.lower), vec1(py, b.upper))
}

fn summary_json(s: &Summary) -> PyResult<String> {
    serde_json::to_string(s).map_err(|e| PyRuntimeError::new_err(format!("summary: {e}")))
}

#[pymethods]
impl PyWorld {
    /// The world's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The movable joints' count.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.robot.dof()
    }

    /// The movable joints' names, in joint-vector order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .robot
            .movable_joints()
            .map(|j| j.name.clone())
            .collect()
    }

    /// The chain links' names, in chain order (the index `jacobian` takes).
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.inner
            .robot
            .links
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }

    /// The tool's link index (the chain's last link).
    #[getter]
    fn tip(&self) -> usize {
        self.inner.robot.tip()
    }

    /// The obstacles' names.
    #[getter]
    fn obstacle_names(&self) -> Vec<String> {
        self.inner
            .obstacles
            .iter()
            .map(|o| o.name.clone())
            .collect()
    }

    /// The control period [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.sim.dt
    }

    /// The simulated duration [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.sim.duration
    }

    /// The engine the world runs on: "rapier", "kinematic" or "mujoco".
    #[getter]
    fn engine(&self) -> String {
        self.inner.sim.engine.to_string()
    }

    /// The 3×n point Jacobian of `point` (world frame; the link's origin when None) on
    /// `link` (index or name) at joint positions `q`.
    #[pyo3(signature = (q, link, point=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let w = &self.inner;
        let q = vector(py, q, w.robot.dof(), "q")?;
        let link = link_index(w, link)?;
        let point = point.map(|p| vector(py, p, 3, "point")).transpose()?;
        Ok(jacobian(py, w, &q, link, point))
    }

    /// The rate bounds (lower, upper) at joint positions `q`: the velocity limits,
    /// tightened so one control period stays within the position limits.
    fn rate_bounds<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bounds<'py>> {
        let q = vector(py, q, self.inner.robot.dof(), "q")?;
        Ok(bounds(py, &self.inner, &q))
    }

    /// The built-in controller's settings (`[controller]` after defaults), for a Python
    /// controller that poses the same rows: scheme, feedback gain, task-speed caps, the
    /// checked links, and the obstacle rows' constants with d_a and d_s resolved.
    #[getter]
    fn controller_settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = &self.inner.controller;
        let p = &c.params;
        let scheme = c.scheme;
        let d = PyDict::new(py);
        d.set_item("scheme", scheme.to_string())?;
        d.set_item("solver", c.solver.to_string())?;
        d.set_item("feedback_gain", c.feedback_gain)?;
        d.set_item("max_task_speed", c.max_task_speed)?;
        d.set_item("max_task_angular_speed", c.max_task_angular_speed)?;
        d.set_item("links", c.links.clone())?;
        d.set_item("self_collision", c.self_collision)?;
        d.set_item("max_joint_acceleration", c.max_joint_acceleration.clone())?;
        d.set_item("best_effort_damping", c.best_effort_damping)?;
        d.set_item("safety_margin", p.safety_margin)?;
        d.set_item("obstacle_velocity", p.obstacle_velocity)?;
        d.set_item("damper_gain", p.damper_gain)?;
        d.set_item("activation_distance", p.activation_distance(scheme))?;
        d.set_item("stop_distance", p.stop_distance_for(scheme))?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "World({:?}, engine={:?}, dof={}, obstacles={})",
            self.inner.name,
            self.inner.sim.engine.to_string(),
            self.inner.robot.dof(),
            self.inner.obstacles.len()
        )
    }
}

/// The first error of a run's Python controller (or a Ctrl-C), shared by the run's
/// controller and its [`Stop`] observer, and by every run of a sweep.
type ErrorSlot = Mutex<Option<PyErr>>;

/// The slot's error is set.
fn failed(slot: &ErrorSlot) -> bool {
    slot.lock().unwrap_or_else(|e| e.into_inner()).is_some()
}

/// Keeps `e` unless an earlier error is there.
fn keep(slot: &ErrorSlot, e: PyErr) {
    slot.lock()
        .unwrap_or_else(|e| e.into_inner())
        .get_or_insert(e);
}

/// A Python callable `(measurement, goal) -> rates` as a [`Controller`]. Its first error
/// (an exception, or rates of the wrong shape or not finite) is kept, the arm is held for
/// that step, and [`Stop`] ends the run. Each call takes the GIL; between calls the run
/// does not hold it.
struct PyController<'a> {
    callable: &'a Py<PyAny>,
    name: String,
    dof: usize,
    error: &'a ErrorSlot,
}

impl PyController<'_> {
    fn call(&self, py: Python<'_>, sensed: &Sensed, goal: &Goal) -> PyResult<Vec<f64>> {
        let m = measurement(py, sensed)?;
        let g = goal_dict(py, goal)?;
        let out = self.callable.bind(py).call1((m, g))?;
        rates_of(
            py,
            &out,
            self.dof,
            &format!("the controller's rates at t = {}", sensed.time),
        )
    }
}

impl Controller for PyController<'_> {
    fn command(&mut self, sensed: &Sensed, goal: &Goal) -> RateCommand {
        if !failed(self.error) {
            match Python::attach(|py| self.call(py, sensed, goal)) {
                Ok(rates) => return RateCommand::rates(rates),
                Err(e) => keep(self.error, e),
            }
        }
        RateCommand::rates(vec![0.0; self.dof])
    }

    fn name(&self) -> &str {
        &self.name
    }
}

/// Ends the run (an error before any file is written) once the Python controller failed,
/// or Python was interrupted (Ctrl-C).
struct Stop<'a> {
    error: &'a ErrorSlot,
    steps: usize,
}

impl Stop<'_> {
    fn check(&mut self) -> std::io::Result<()> {
        self.steps += 1;
        if !failed(self.error)
            && self.steps.is_multiple_of(64)
            && let Err(e) = Python::attach(|py| py.check_signals())
        {
            keep(self.error, e);
        }
        match failed(self.error) {
            true => Err(std::io::Error::other("stopped from Python")),
            false => Ok(()),
        }
    }
}

impl Observer for Stop<'_> {
    fn start(&mut self, _: &Moment) -> std::io::Result<()> {
        self.check()
    }
    fn step(&mut self, _: &Moment) -> std::io::Result<()> {
        self.check()
    }
    fn finish(&mut self, _: &Summary) -> std::io::Result<()> {
        self.check()
    }
}

/// The runner of `w`, with the Python `controller` in the loop when given (named
/// `name`, errors kept in `error`).
fn runner<'w>(
    w: &'w World,
    controller: Option<&'w Py<PyAny>>,
    name: &str,
    error: &'w ErrorSlot,
) -> Runner<'w> {
    let runner = Runner::new(w);
    match controller {
        Some(c) => runner.with_controller(Box::new(PyController {
            callable: c,
            name: name.to_string(),
            dof: w.robot.dof(),
            error,
        })),
        None => runner,
    }
}

/// Lower and upper joint-rate bounds, as numpy arrays.
type Bounds<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// What a run returns to Python: summary.json's text, trace.csv's columns
/// ([`trace_columns`]), events.jsonl's text, and every step's commanded rates as
/// computed (trace.csv rounds them to its printed digits).
type RunTexts<'py> = (
    String,
    Bound<'py, PyDict>,
    String,
    Bound<'py, PyArray2<f64>>,
);

/// trace.csv's text as its columns ([`trace_columns`]): the package's one trace reader.
#[pyfunction]
fn parse_trace<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    trace_columns(py, text)
}

/// Every step's commanded joint rates, unrounded.
#[derive(Default)]
struct Commands(Vec<Vec<f64>>);

impl Observer for Commands {
    fn start(&mut self, _: &Moment) -> std::io::Result<()> {
        Ok(())
    }
    fn finish(&mut self, _: &Summary) -> std::io::Result<()> {
        Ok(())
    }
    fn step(&mut self, m: &Moment) -> std::io::Result<()> {
        self.0.push(m.record.command.rates.clone());
        Ok(())
    }
}

/// trace.csv's columns by name: a float64 array for a column of numbers, an array of
/// str for a text column (status, safe_action, contacts). The trace is written without
/// quoting (no cell holds a comma), so a line splits at its commas.
fn trace_columns<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mut lines = text.lines();
    let Some(header) = lines.next() else {
        return Ok(d);
    };
    let header: Vec<&str> = header.split(',').collect();
    let mut cells: Vec<Vec<&str>> = vec![Vec::new(); header.len()];
    for line in lines {
        for (column, cell) in cells.iter_mut().zip(line.split(',')) {
            column.push(cell);
        }
    }
    let np = py.import("numpy")?;
    for (name, column) in header.iter().zip(cells) {
        let numbers: Result<Vec<f64>, _> = column.iter().map(|c| c.parse::<f64>()).collect();
        match numbers {
            Ok(v) => d.set_item(*name, PyArray1::from_vec(py, v))?,
            Err(_) => {
                let kw = PyDict::new(py);
                kw.set_item("dtype", "str")?;
                d.set_item(*name, np.call_method("array", (column,), Some(&kw))?)?
            }
        }
    }
    Ok(d)
}

/// Runs `world` (on `engine` when given), with `controller` in the loop when given;
/// writes the run folder into `out` when given. Returns summary.json, trace.csv and
/// events.jsonl as text.
#[pyfunction]
#[pyo3(signature = (world, engine=None, out=None, controller=None))]
fn run<'py>(
    py: Python<'py>,
    world: &PyWorld,
    engine: Option<String>,
    out: Option<PathBuf>,
    controller: Option<Py<PyAny>>,
) -> PyResult<RunTexts<'py>> {
    let w = with_engine(&world.inner, engine)?;
    let error = ErrorSlot::new(None);
    // What was there before the run: a failed Python controller leaves nothing behind.
    let existed = out
        .as_ref()
        .map(|d| (d.exists(), d.join(LOCK_FILE).exists()));
    // The GIL is released while the run works; the controller takes it for each call.
    let result = py.detach(|| {
        let mut stop = Stop {
            error: &error,
            steps: 0,
        };
        let runner = runner(&w, controller.as_ref(), "python", &error);
        let mut events = EventLog::default();
        let mut commands = Commands::default();
        match &out {
            Some(dir) => run_into(runner, dir, &mut [&mut stop, &mut events, &mut commands])
                .and_then(|s| {
                    let trace = std::fs::read_to_string(dir.join(TRACE))?;
                    Ok((s, trace, events, commands))
                }),
            None => {
                let mut buf = Vec::new();
                let s = {
                    let mut trace = TraceWriter::new(&mut buf);
                    run_with(
                        runner,
                        &mut [&mut stop, &mut trace, &mut events, &mut commands],
                    )
                };
                s.map(|s| {
                    (
                        s,
                        String::from_utf8_lossy(&buf).into_owned(),
                        events,
                        commands,
                    )
                })
            }
        }
    });
    if let Some(e) = error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        // Nothing of the run stays (the run's files were never put in place; the lock,
        // released, was ours): a lock file made for it goes, and so does a folder made
        // for it.
        if let (Some(dir), Some((dir_existed, lock_existed))) = (&out, existed) {
            if !lock_existed {
                let _ = std::fs::remove_file(dir.join(LOCK_FILE));
            }
            if !dir_existed {
                let _ = std::fs::remove_dir(dir);
            }
        }
        return Err(e);
    }
    match result {
        Ok((s, trace, events, commands)) => Ok((
            summary_json(&s)?,
            trace_columns(py, &trace)?,
            events.jsonl(),
            array2(py, commands.0, w.robot.dof()),
        )),
        Err(e) => Err(PyOSError::new_err(match &out {
            Some(dir) => format!("{}: {e}", dir.display()),
            None => e.to_string(),
        })),
    }
}

/// One variant folder of a sweep as Python gets it back: its name, its `--set`
/// overrides, the user's controller in the loop (None: the built-in one), runs.jsonl's
/// and summary.json's text.
type VariantTexts = (String, Vec<String>, Option<String>, String, String);

/// What a sweep returns to Python: each variant folder, and comparison.json's and
/// comparison.md's text (None for a sweep of one folder).
type SweepTexts = (Vec<VariantTexts>, Option<(String, String)>);

/// A library error as an exception: a world's located error as [`WorldError`], anything
/// else as `ValueError` (bad options) or `OSError` (the sweep's folder).
fn sweep_error(e: stress::SweepError) -> PyErr {
    match e {
        stress::SweepError::Io { .. } => PyOSError::new_err(e.to_string()),
        e => PyValueError::new_err(e.to_string()),
    }
}

fn variant_error(e: VariantWorldError) -> PyErr {
    match e {
        VariantWorldError::World {
            variant,
            sets,
            error,
        } => {
            let err = world_error(*error);
            if !sets.is_empty() {
                Python::attach(|py| {
                    let msg = format!("variant {variant} ({}): {}", sets.join(" "), err.value(py));
                    let v = err.value(py);
                    let _ = v.setattr("args", (msg,));
                });
            }
            err
        }
        VariantWorldError::NoStress { ref file, .. } => {
            let err = WorldError::new_err(e.to_string());
            Python::attach(|py| {
                let v = err.value(py);
                let _ = v.setattr("location", file.display().to_string());
                let _ = v.setattr(
                    "detail",
                    "no [stress] table; expected one describing the scenario family",
                );
            });
            err
        }
        e => PyValueError::new_err(e.to_string()),
    }
}

/// A controller's name as a variant folder: letters, digits, `-`, `_`, `.`, not one of
/// `taken`.
fn controller_name(name: &str, taken: &[String]) -> PyResult<()> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if !ok {
        return Err(PyValueError::new_err(format!(
            "controller name {name:?}: expected a folder name of letters, digits, '-', '_' or '.'"
        )));
    }
    if [
        "comparison",
        "sweep.json",
        "runs.jsonl",
        "summary.json",
        "clearance.lock",
    ]
    .iter()
    .any(|r| name.starts_with(r))
    {
        return Err(PyValueError::new_err(format!(
            "controller name {name:?}: the sweep's own files take that name; expected another"
        )));
    }
    if taken.iter().any(|t| t == name) {
        return Err(PyValueError::new_err(format!(
            "controller name {name:?}: a variant of the sweep has that name already; expected names that differ"
        )));
    }
    Ok(())
}

/// Runs the pending seeds of one variant into `dir` (which `claim` holds), each seed's
/// scenario with the Python `controller` in the loop when given; the GIL released
/// while Rust works. A failed controller stops the sweep: no record of that seed.
fn sweep_folder(
    py: Python<'_>,
    base: &World,
    plan: &SeedPlan,
    dir: &Path,
    jobs: usize,
    controller: Option<(&str, &Py<PyAny>)>,
) -> PyResult<Vec<RunRecord>> {
    let (seeds, _) = stress::pending(plan, dir).map_err(sweep_error)?;
    let error = ErrorSlot::new(None);
    let stopped = || std::io::Error::other("stopped from Python");
    let run_one = |seed: u64| -> std::io::Result<RunRecord> {
        if failed(&error) {
            return Err(stopped());
        }
        let record = match controller {
            // The built-in controller, with the observer that ends a run on Ctrl-C.
            None => stress::run_seed_with(base, seed, &|w| {
                let mut stop = Stop {
                    error: &error,
                    steps: 0,
                };
                run_with(Runner::new(w), &mut [&mut stop])
            }),
            // The worker thread keeps one Python thread state for the run (attached once,
            // the GIL released at once): each controller call then only takes the GIL,
            // instead of making and dropping a thread state a call.
            Some((name, c)) => Python::attach(|py| {
                py.detach(|| {
                    stress::run_seed_with(base, seed, &|w| {
                        let mut stop = Stop {
                            error: &error,
                            steps: 0,
                        };
                        run_with(runner(w, Some(c), name, &error), &mut [&mut stop])
                    })
                })
            }),
        };
        match failed(&error) {
            true => Err(stopped()),
            false => Ok(record),
        }
    };
    // The sweep runs on a thread of its own; this (the main) thread, where CPython
    // delivers signals, looks for a Ctrl-C every 50 ms and stops the sweep with it.
    let v = std::thread::scope(|s| {
        let sweep =
            s.spawn(|| stress::run_variant_with(&seeds, dir, jobs, &run_one, &|_, _, _| {}));
        while !sweep.is_finished() {
            if let Err(e) = py.check_signals() {
                keep(&error, e);
            }
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(50)));
        }
        sweep.join()
    })
    .map_err(|_| PyRuntimeError::new_err("the sweep's thread panicked"))?;
    if let Some(e) = error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    Ok(v.map_err(sweep_error)?.records)
}

/// The texts of a variant folder just swept.
fn folder_texts(
    dir: &Path,
    name: &str,
    sets: &[String],
    controller: Option<&str>,
) -> PyResult<VariantTexts> {
    let read = |f: &str| {
        let path = dir.join(f);
        std::fs::read_to_string(&path)
            .map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))
    };
    Ok((
        name.to_string(),
        sets.to_vec(),
        controller.map(str::to_string),
        read("runs.jsonl")?,
        read("summary.json")?,
    ))
}

/// `clearance stress` from Python: the seeds `stress.seed ..` (`runs` of them) of the
/// world's `[stress]` family into `out`, with `vary` (`KEY=V1,V2,...` options) as
/// `--vary` takes them, and each of `controllers` (name, callable) as one more variant
/// folder run on the world as loaded. Without `vary` and controllers, one folder as
/// the command line's; else one folder a variant and the comparison.
#[pyfunction]
#[pyo3(name = "stress", signature = (world, out, runs=100, vary=Vec::new(), jobs=None, controllers=Vec::new(), resume=false))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    world: &PyWorld,
    out: PathBuf,
    runs: u64,
    vary: Vec<String>,
    jobs: Option<usize>,
    controllers: Vec<(String, Py<PyAny>)>,
    resume: bool,
) -> PyResult<SweepTexts> {
    let base = &*world.inner;
    let (file, sets) = (&world.path, &world.sets);
    let Some(spec) = &base.stress else {
        return Err(variant_error(VariantWorldError::NoStress {
            file: file.clone(),
            variant: String::new(),
        }));
    };
    let variants = stress::variants(&vary).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let built_in = match (vary.is_empty(), controllers.is_empty()) {
        // Only the user's controllers: no built-in variant.
        (true, false) => Vec::new(),
        _ => py
            .detach(|| stress::load_variants(file, sets, &variants))
            .map_err(variant_error)?,
    };
    let plan = SeedPlan::new(spec.seed, runs, Shard::WHOLE)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=stress::MAX_JOBS).contains(&jobs) {
        return Err(PyValueError::new_err(format!(
            "jobs {jobs}: expected 1 to {}",
            stress::MAX_JOBS
        )));
    }
    std::fs::create_dir_all(&out)
        .map_err(|e| PyOSError::new_err(format!("cannot create {}: {e}", out.display())))?;
    let claim = |dir: &Path, id: &SweepIdentity| {
        py.detach(|| stress::claim(dir, id, resume))
            .map_err(sweep_error)
    };
    if vary.is_empty() && controllers.is_empty() {
        let id = SweepIdentity::new(base, file, sets, &[], &plan);
        let _held = claim(&out, &id)?;
        sweep_folder(py, base, &plan, &out, jobs, None)?;
        return Ok((vec![folder_texts(&out, "base", &[], None)?], None));
    }
    let names: Vec<String> = controllers.iter().map(|(n, _)| n.clone()).collect();
    let mut taken: Vec<String> = match built_in.is_empty() {
        true => Vec::new(),
        false => variants.iter().map(|v| v.name.clone()).collect(),
    };
    for n in &names {
        controller_name(n, &taken)?;
        taken.push(n.clone());
    }
    let top = SweepIdentity::new(base, file, sets, &vary, &plan).with_controllers(names);
    let _top = py
        .detach(|| stress::claim_top(&out, &top, resume))
        .map_err(sweep_error)?;
    let mut all = Vec::new();
    let mut texts = Vec::new();
    for (v, w) in variants.iter().zip(&built_in) {
        let dir = out.join(&v.name);
        let all_sets: Vec<String> = sets.iter().chain(&v.sets).cloned().collect();
        let _held = claim(&dir, &SweepIdentity::new(w, file, &all_sets, &[], &plan))?;
        let records = sweep_folder(py, w, &plan, &dir, jobs, None)?;
        texts.push(folder_texts(&dir, &v.name, &v.sets, None)?);
        all.push((v.name.clone(), v.sets.clone(), records));
    }
    for (name, c) in &controllers {
        let dir = out.join(name);
        let id =
            SweepIdentity::new(base, file, sets, &[], &plan).with_controllers(vec![name.clone()]);
        let _held = claim(&dir, &id)?;
        let records = sweep_folder(py, base, &plan, &dir, jobs, Some((name, c)))?;
        texts.push(folder_texts(&dir, name, &[], Some(name))?);
        all.push((name.clone(), Vec::new(), records));
    }
    let c = stress::write_comparison(&out, &all).map_err(sweep_error)?;
    let path = out.join("comparison.json");
    let json = std::fs::read_to_string(&path)
        .map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
    Ok((texts, Some((json, c.markdown()))))
}

/// `w` on `engine` ("rapier", "kinematic" or "mujoco") when given, else `w` as it is.
fn with_engine(w: &Arc<World>, engine: Option<String>) -> PyResult<Arc<World>> {
    let Some(e) = engine else {
        return Ok(w.clone());
    };
    let kind = clearance::physics::EngineKind::parse_available(&e)
        .map_err(|err| PyValueError::new_err(format!("engine {e:?}: {err}")))?;
    let mut w2 = World::clone(w);
    w2.sim.engine = kind;
    Ok(Arc::new(w2))
}

type RunnerOf<'a> = Option<Runner<'a>>;

self_cell::self_cell!(
    struct SimCell {
        owner: Arc<World>,
        #[not_covariant]
        dependent: RunnerOf,
    }
);

/// A world run step by step from Python: read `measure()` and `goal()`, give
/// `step(rates)`; `summary()` ends it and judges it as a whole run is.
#[pyclass(name = "Sim", unsendable, module = "clearance._clearance")]
struct PySim {
    cell: SimCell,
}

impl PySim {
    fn with<R>(&self, f: impl FnOnce(&World, &Runner<'_>) -> PyResult<R>) -> PyResult<R> {
        self.cell.with_dependent(|w, r| match r {
            Some(r) => f(w, r),
            None => Err(PyRuntimeError::new_err(
                "the run is finished: summary() was taken",
            )),
        })
    }
}

#[pymethods]
impl PySim {
    #[new]
    #[pyo3(signature = (world, engine=None))]
    fn new(world: &PyWorld, engine: Option<String>) -> PyResult<Self> {
        let w = with_engine(&world.inner, engine)?;
        Ok(PySim {
            cell: SimCell::new(w, |w| Some(Runner::new(w))),
        })
    }

    /// What the controller sees now (after the world's latency and noise): time, joint
    /// positions and rates, link and obstacle poses, each measured pair.
    fn measure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with(|_, r| measurement(py, r.sensed()))
    }

    /// The task's goal at the present time: position, velocity, orientation.
    fn goal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with(|_, r| goal_dict(py, &r.goal_now()))
    }

    /// The simulated time [s].
    #[getter]
    fn time(&self) -> PyResult<f64> {
        self.with(|_, r| Ok(r.truth().exact.time))
    }

    /// True once the world's duration was simulated (or the run diverged).
    #[getter]
    fn finished(&self) -> bool {
        self.cell
            .with_dependent(|_, r| r.as_ref().is_none_or(Runner::finished))
    }

    /// The 3×n point Jacobian of `point` (world; the link's origin when None) on `link`
    /// (index or name), at the sensed joint positions.
    #[pyo3(signature = (link, point=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        link: &Bound<'py, PyAny>,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.with(|w, r| {
            let link = link_index(w, link)?;
            let point = point.map(|p| vector(py, p, 3, "point")).transpose()?;
            Ok(jacobian(py, w, &r.sensed().joint_positions, link, point))
        })
    }

    /// The rate bounds (lower, upper) at the sensed joint positions.
    fn rate_bounds<'py>(&self, py: Python<'py>) -> PyResult<Bounds<'py>> {
        self.with(|w, r| Ok(bounds(py, w, &r.sensed().joint_positions)))
    }

    /// Advances one control period with `joint_rates` (one finite number a movable
    /// joint); returns the judged step: time, tracking error, clearances, contacts.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        joint_rates: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.cell.borrow_owner().robot.dof();
        let rates = rates_of(py, joint_rates, n, "joint_rates")?;
        self.cell.with_dependent_mut(|_, r| {
            let r = r.as_mut().ok_or_else(|| {
                PyRuntimeError::new_err("the run is finished: summary() was taken")
            })?;
            let rec = r.step_with(rates).map_err(rates_error)?;
            let d = PyDict::new(py);
            d.set_item("time", rec.time)?;
            d.set_item("tracking_error", rec.tracking_error)?;
            d.set_item("desired", vec1(py, p3(&rec.desired)))?;
            d.set_item("actual", vec1(py, p3(&rec.actual)))?;
            d.set_item("clearance", vec1(py, rec.clearance.clone()))?;
            let contacts = PyList::empty(py);
            for c in &rec.contacts {
                contacts.append(*c)?;
            }
            d.set_item("contacts", contacts)?;
            d.set_item("diverged", r.diverged())?;
            Ok(d)
        })
    }

    /// Kinematic obstacle `obstacle` (index or name) from now on at `position` [m],
    /// moving at `velocity` [m/s] (still when None): seen there by the next measurement.
    #[pyo3(signature = (obstacle, position, velocity=None))]
    fn move_obstacle<'py>(
        &mut self,
        py: Python<'py>,
        obstacle: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<()> {
        let w = self.cell.borrow_owner().clone();
        let index = obstacle_index(&w, obstacle)?;
        let p = vector(py, position, 3, "position")?;
        let v = velocity
            .map(|v| vector(py, v, 3, "velocity"))
            .transpose()?
            .unwrap_or_else(|| vec![0.0; 3]);
        self.cell.with_dependent_mut(|_, r| {
            let r = r.as_mut().ok_or_else(|| {
                PyRuntimeError::new_err("the run is finished: summary() was taken")
            })?;
            r.steer_obstacle(
                index,
                Point3::new(p[0], p[1], p[2]),
                Vector3::new(v[0], v[1], v[2]),
            )
            .map_err(|e| PyValueError::new_err(e.to_string()))
        })
    }

    /// From now on the goal is `position` [m] moving at `velocity` [m/s] (still when
    /// None), the orientation goal kept: the judge measures tracking against it.
    #[pyo3(signature = (position, velocity=None))]
    fn set_goal<'py>(
        &mut self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<()> {
        let p = vector(py, position, 3, "position")?;
        let v = velocity
            .map(|v| vector(py, v, 3, "velocity"))
            .transpose()?
            .unwrap_or_else(|| vec![0.0; 3]);
        self.cell.with_dependent_mut(|_, r| {
            let r = r.as_mut().ok_or_else(|| {
                PyRuntimeError::new_err("the run is finished: summary() was taken")
            })?;
            let mut g = r.goal_now();
            g.position = Point3::new(p[0], p[1], p[2]);
            g.velocity = Vector3::new(v[0], v[1], v[2]);
            r.set_goal(g)
                .map_err(|e| PyValueError::new_err(e.to_string()))
        })
    }

    /// Ends the run and returns summary.json's text: the steps taken, judged as a run is.
    fn summary_json(&mut self) -> PyResult<String> {
        let s = self
            .cell
            .with_dependent_mut(|_, r| r.take().map(Runner::finish));
        match s {
            Some(s) => summary_json(&s),
            None => Err(PyRuntimeError::new_err(
                "the run is finished: summary() was taken",
            )),
        }
    }
}

/// The compiled part of the `clearance` package.
#[pymodule]
fn _clearance(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("WorldError", m.py().get_type::<WorldError>())?;
    m.add_class::<PyWorld>()?;
    m.add_class::<PySim>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(parse_trace, m)?)?;
    Ok(())
}
