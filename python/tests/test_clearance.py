"""The Python package against the library and the command line: loading with overrides
and its located errors, whole runs and their files, stepping, and controllers of the
user's own written in Python (numpy), judged on the simulated bodies."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import clearance

ROOT = Path(__file__).resolve().parents[2]
WORLDS = ROOT / "worlds"
CROSSING = WORLDS / "crossing.toml"
CIRCLE = WORLDS / "paper_circle.toml"
CLI = ROOT / "target" / "release" / "clearance"
# Timing figures differ from run to run; every other summary field is deterministic.
TIMING = {"wall_time", "realtime_factor", "control_time_us", "measure_time_us"}


def twin(path, **sets):
    return clearance.load(path, set={"sim.engine": "kinematic", **sets})


def untimed(summary):
    return {k: v for k, v in summary.items() if k not in TIMING}


def cli(*args):
    """The command line's (exit code, stdout, stderr); skipped where it is not built, unless
    CLEARANCE_REQUIRE_CLI=1 (CI, after cargo test built it) demands it."""
    if not CLI.exists():
        if os.environ.get("CLEARANCE_REQUIRE_CLI") == "1":
            pytest.fail(f"{CLI} is missing: build it with cargo build --release")
        pytest.skip(f"{CLI} not built")
    p = subprocess.run([str(CLI), *args], capture_output=True, text=True, cwd=ROOT)
    return p.returncode, p.stdout, p.stderr


def flat(text):
    """The text without its whitespace and box drawing: the command line's report wraps
    its message to the terminal's width and frames it."""
    return "".join(c for c in text if not c.isspace() and c not in "│×╭╰─┬·")


def hold(measurement, goal):
    return np.zeros_like(measurement["joint_positions"])


# ---- load ----------------------------------------------------------------------------


def test_load_gives_the_world_with_its_overrides():
    w = clearance.load(CROSSING)
    assert w.name == "crossing"
    assert w.dof == 7 and len(w.joint_names) == 7
    assert w.engine == "rapier"
    assert w.obstacle_names == ["crosser"]
    assert w.link_names[w.tip] == "tool"
    assert w.dt == 0.005 and w.duration == 10.0
    o = clearance.load(CROSSING, set={"sim.engine": "kinematic", "sim.dt": 0.01, "sim.duration": 2})
    assert (o.engine, o.dt, o.duration) == ("kinematic", 0.01, 2.0)
    assert "crossing" in repr(o)


def test_override_values_are_written_as_toml_literals():
    lit = clearance.toml_literal
    assert lit(True) == "true" and lit(False) == "false"
    assert lit(3) == "3" and lit(0.5) == "0.5" and lit(1e-5) == "1e-05"
    assert lit(float("inf")) == "inf" and lit(float("nan")) == "nan"
    assert lit("none") == "none" and lit("true") == '"true"' and lit('a"b') == '"a\\"b"'
    assert lit([1.0, 2, "a b"]) == '[1.0, 2, "a b"]'
    assert lit({"type": "a b", "radius": 0.1}) == '{ "type" = "a b", "radius" = 0.1 }'
    assert lit(np.float64(0.25)) == "0.25"
    with pytest.raises(TypeError, match="cannot write"):
        lit(object())
    # a string override sets a word as the command line's bare word does
    w = twin(CROSSING, **{"controller.scheme": "damper", "sim.duration": 0.05})
    assert clearance.run(w).summary["scheme"] == "damper"


def test_a_bad_world_raises_world_error_with_the_command_lines_located_message(tmp_path):
    bad = tmp_path / "bad.toml"
    text = CROSSING.read_text().replace("dt = 0.005", 'dt = "fast"')
    assert text != CROSSING.read_text()
    bad.write_text(text)
    with pytest.raises(clearance.WorldError) as e:
        clearance.load(bad)
    message = str(e.value)
    line = text.splitlines().index('dt = "fast"') + 1
    assert message.startswith(f"{bad}:{line}:"), message
    assert "number" in message, message
    assert e.value.location.startswith(f"{bad}:{line}:")
    assert e.value.detail in message
    code, _, err = cli("run", str(bad), "--out", str(tmp_path / "never"))
    assert code == 2
    assert flat(message) in flat(err), err
    assert not (tmp_path / "never").exists()


def test_a_bad_override_and_a_missing_file_raise_world_error(tmp_path):
    with pytest.raises(clearance.WorldError, match="scheme") as e:
        clearance.load(CROSSING, set={"controller.scheme": "bogus"})
    code, _, err = cli("run", str(CROSSING), "--set", "controller.scheme=bogus", "--out", str(tmp_path / "x"))
    assert code == 2 and flat(e.value.detail) in flat(err), err
    with pytest.raises(clearance.WorldError, match="nowhere.toml"):
        clearance.load(tmp_path / "nowhere.toml")
    assert issubclass(clearance.WorldError, Exception)


# ---- run -----------------------------------------------------------------------------


def test_a_run_of_crossing_on_the_twin_matches_its_folder_and_the_command_line(tmp_path):
    w = twin(CROSSING)
    out = tmp_path / "run"
    r = clearance.run(w, out=out)
    s = r.summary
    assert s["world"] == "crossing" and s["engine"] == "kinematic" and s["controller"] == "qp"
    assert s["collision_free"] is True and s["task"]["kept"] is True
    assert s["steps"] == 2000
    # the folder holds what the result holds
    names = {p.name for p in out.iterdir()}
    assert {"trace.csv", "playback.json", "events.jsonl", "summary.json", "run.json"} <= names
    assert json.loads((out / "summary.json").read_text()) == s
    events = [json.loads(l) for l in (out / "events.jsonl").read_text().splitlines()]
    assert r.events == events
    assert all({"time", "kind"} <= set(e) for e in r.events)
    # the trace: one array a column, the t = 0 row and one a step
    header = (out / "trace.csv").read_text().splitlines()[0].split(",")
    assert list(r.trace) == header
    assert all(len(c) == s["steps"] + 1 for c in r.trace.values())
    t = r.trace["time"]
    assert t.dtype == np.float64 and t[0] == 0.0 and abs(t[-1] - 10.0) < 1e-9
    assert np.all(np.diff(t) > 0)
    assert r.trace["status"].dtype.kind == "U"
    # without a folder: the same run
    again = clearance.run(w)
    assert untimed(again.summary) == untimed(s)
    assert again.events == r.events
    assert np.array_equal(again.trace["tracking_error"], r.trace["tracking_error"])
    # the command line on the same world writes the same verdicts
    cli_out = tmp_path / "cli"
    code, _, err = cli("run", str(CROSSING), "--set", "sim.engine=kinematic", "--out", str(cli_out))
    assert code == 0, err
    cli_summary = json.loads((cli_out / "summary.json").read_text())
    assert cli_summary["collision_free"] == s["collision_free"]
    assert untimed(cli_summary) == untimed(s)


BUNDLED = sorted(WORLDS.glob("*.toml"))


@pytest.mark.parametrize("path", BUNDLED, ids=[p.stem for p in BUNDLED])
def test_every_bundled_world_gives_the_command_lines_summary(path, tmp_path):
    # Its own engine (Rapier for most), its first 1.5 s: every summary number but the
    # wall-clock timings equal.
    sets = {"sim.duration": 1.5}
    r = clearance.run(clearance.load(path, set=sets))
    code, _, err = cli("run", str(path), "--set", "sim.duration=1.5", "--out", str(tmp_path / "c"))
    theirs = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert untimed(r.summary) == untimed(theirs)
    # Exit 1 when an [expect] of the world fails (some need the whole duration).
    met = all(e["pass"] for e in theirs.get("expectations", []))
    assert code == (0 if met else 1), err
    assert r.summary["steps"] > 0


def test_the_engine_argument_picks_the_engine():
    w = clearance.load(CROSSING, set={"sim.duration": 0.2})
    rapier = clearance.run(w, engine="rapier").summary
    twin_ = clearance.run(w, engine="kinematic").summary
    assert (rapier["engine"], twin_["engine"]) == ("rapier", "kinematic")
    assert rapier["steps"] == twin_["steps"] == 40
    with pytest.raises(ValueError, match="engine"):
        clearance.run(w, engine="bullet")
    with pytest.raises(ValueError, match="engine"):
        clearance.Sim(w, engine="bullet")


def test_trace_frame_needs_pandas_and_gives_the_trace():
    r = clearance.run(twin(CROSSING, **{"sim.duration": 0.05}))
    assert "RunResult" in repr(r)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas"):
            r.trace_frame()
    else:
        df = r.trace_frame()
        assert list(df.columns) == list(r.trace) and len(df) == r.summary["steps"] + 1


# ---- stepping ------------------------------------------------------------------------


def test_a_sim_gives_the_sensed_measurement_goal_jacobian_and_bounds():
    w = twin(CROSSING)
    sim = clearance.Sim(w)
    m = sim.measure()
    n = w.dof
    assert m["time"] == 0.0 and sim.time == 0.0
    assert m["joint_positions"].shape == (n,) and m["joint_rates"].shape == (n,)
    links = len(w.link_names)
    assert m["link_positions"].shape == (links, 3)
    assert m["link_rotations"].shape == (links, 3, 3)
    r = m["link_rotations"][w.tip]
    assert np.allclose(r @ r.T, np.eye(3))
    assert m["obstacle_positions"].shape == (1, 3)
    assert np.allclose(m["obstacle_positions"][0], [-0.235, -0.5, 0.81])
    assert len(m["pairs"]["distance"]) == 0, "the ball starts out of the measuring range"
    g = sim.goal()
    assert np.allclose(g["position"], m["link_positions"][w.tip])  # a hold task
    assert np.allclose(g["velocity"], 0.0)
    lo, hi = sim.rate_bounds()
    assert lo.shape == hi.shape == (n,) and np.all(lo <= 0) and np.all(hi >= 0) and np.all(lo < hi)
    wlo, whi = w.rate_bounds(m["joint_positions"])
    assert np.array_equal(lo, wlo) and np.array_equal(hi, whi)
    # the Jacobian predicts the tool's motion over one step of the twin
    j = sim.jacobian(w.tip)
    assert j.shape == (3, n)
    assert np.array_equal(j, sim.jacobian("tool"))
    assert np.array_equal(j, w.jacobian(m["joint_positions"], w.tip, m["link_positions"][w.tip]))
    v = np.linspace(-0.2, 0.2, n)
    before = m["link_positions"][w.tip]
    rec = sim.step(v)
    after = sim.measure()["link_positions"][w.tip]
    assert abs(rec["time"] - w.dt) < 1e-12 and abs(sim.time - w.dt) < 1e-12
    predicted = j @ v * w.dt
    assert np.linalg.norm(after - before - predicted) < 1e-2 * np.linalg.norm(predicted)
    assert np.allclose(rec["actual"], after)
    assert rec["clearance"].shape == (1,) and rec["contacts"] == [] and rec["diverged"] is False
    # held still, the arm is reached by the ball: its pairs are measured
    while len(m["pairs"]["distance"]) == 0 and not sim.finished:
        sim.step(np.zeros(n))
        m = sim.measure()
    pairs = m["pairs"]
    k = len(pairs["distance"])
    assert k > 0 and sim.time < 5.0
    assert pairs["point1"].shape == (k, 3) and pairs["normal"].shape == (k, 3)
    assert np.allclose(np.linalg.norm(pairs["normal"], axis=1), 1.0)
    assert np.all(pairs["obstacle"] == 0)
    # the ball moves at 0.1 m/s along y
    assert np.allclose(pairs["obstacle_velocity"], [0.0, 0.1, 0.0])
    # the witness points are `distance` apart, along the normal
    gap = pairs["point1"] - pairs["point2"]
    assert np.allclose(np.linalg.norm(gap, axis=1), np.abs(pairs["distance"]), atol=1e-9)
    assert np.allclose(np.einsum("ij,ij->i", gap, pairs["normal"]), pairs["distance"], atol=1e-9)
    assert set(m["self_pairs"]) >= {"link", "other", "distance", "point1", "point2", "normal"}
    with pytest.raises(KeyError, match="no link named"):
        sim.jacobian("elbow_of_nobody")
    with pytest.raises(IndexError):
        sim.jacobian(links)


def test_a_sim_refuses_bad_rates_and_advances_nothing():
    w = twin(CROSSING)
    sim = clearance.Sim(w)
    with pytest.raises(ValueError, match="expected 7 joint rates.*got 6"):
        sim.step(np.zeros(6))
    bad = np.zeros(7)
    bad[3] = np.nan
    with pytest.raises(ValueError, match="joint rate 3 is NaN"):
        sim.step(bad)
    with pytest.raises(ValueError, match="1-D"):
        sim.step(np.zeros((7, 1)))
    with pytest.raises(ValueError, match="not an array of numbers"):
        sim.step(["a"] * 7)
    assert sim.time == 0.0
    sim.step([0.0] * 7)  # a list will do
    assert sim.time == w.dt


def test_a_held_sim_is_hit_by_the_ball_as_a_held_run_is():
    w = twin(CROSSING)
    sim = clearance.Sim(w)
    steps = 0
    while not sim.finished:
        sim.step(np.zeros(w.dof))
        steps += 1
    with pytest.raises(RuntimeError, match="finished"):
        sim.step(np.zeros(w.dof))
    s = sim.summary()
    assert steps == 2000 and s["steps"] == 2000
    assert s["controller"] == "external"
    assert s["collision_free"] is False and s["first_contact"]["obstacle"] == "crosser"
    held = clearance.run(w, controller=hold).summary
    assert held["controller"] == "python"
    keep = lambda d: {k: v for k, v in untimed(d).items() if k != "controller"}  # noqa: E731
    assert keep(s) == keep(held)
    with pytest.raises(RuntimeError, match="summary"):
        sim.summary()
    with pytest.raises(RuntimeError, match="summary"):
        sim.measure()
    assert sim.finished


def test_a_sim_steers_the_ball_away_and_the_held_arm_stays_clear():
    w = twin(CROSSING)
    sim = clearance.Sim(w)
    sim.step(np.zeros(w.dof))
    start = sim.measure()["obstacle_positions"][0]
    sim.move_obstacle("crosser", start + [0.0, -1.0, 0.0], velocity=[0.0, 0.0, 0.1])
    sim.step(np.zeros(w.dof))
    m = sim.measure()
    # Placed where it was put, carried one period on at its new velocity.
    assert np.allclose(m["obstacle_positions"][0], start + [0.0, -1.0, w.dt * 0.1], atol=1e-12)
    while not sim.finished:
        sim.step(np.zeros(w.dof))
    s = sim.summary()
    # Held still, the arm is hit by the ball the world file sends (the test above); the
    # ball steered away never touches it.
    assert s["collision_free"] is True and s["steered"] is True
    sim = clearance.Sim(w)
    with pytest.raises(KeyError, match="crosser"):
        sim.move_obstacle("nothing", [0, 0, 0])
    with pytest.raises(IndexError, match="1 obstacles"):
        sim.move_obstacle(1, [0, 0, 0])
    with pytest.raises(IndexError, match="obstacle -1"):
        sim.move_obstacle(-1, [0, 0, 0])
    with pytest.raises(ValueError, match="finite"):
        sim.move_obstacle(0, [np.nan, 0, 0])
    with pytest.raises(ValueError, match="3 numbers"):
        sim.move_obstacle(0, [0, 0])
    assert "steered" not in clearance.run(w, controller=hold).summary


def test_a_sim_tracks_a_goal_set_from_python_and_is_judged_against_it():
    w = twin(CROSSING, **{"sim.duration": 1.0})
    sim = clearance.Sim(w)
    first = sim.goal()["position"]
    goal = first + [0.0, 0.0, 0.02]
    sim.set_goal(goal)
    assert np.allclose(sim.goal()["position"], goal)
    gain = w.controller_settings["feedback_gain"]
    while not sim.finished:
        m = sim.measure()
        g = sim.goal()
        re = m["link_positions"][w.tip]
        j = sim.jacobian(w.tip)
        v = g["velocity"] + gain * (g["position"] - re)
        rec = sim.step(j.T @ np.linalg.solve(j @ j.T, v))
    assert np.allclose(rec["desired"], goal)
    assert rec["tracking_error"] < 1e-4
    assert np.linalg.norm(rec["actual"] - first) > 0.019
    s = sim.summary()
    assert s["steered"] is True
    # The judge measured against the new goal, 20 mm away: after the first step, which
    # closes K·dt = 25 % of the gap, 15 mm are left.
    assert 0.0145 < s["max_tracking_error"] < 0.0155
    with pytest.raises(ValueError, match="finite"):
        clearance.Sim(w).set_goal([np.inf, 0, 0])


def test_controller_settings_are_the_worlds_controller_after_defaults():
    w = twin(CROSSING, **{"controller.scheme": "damper", "controller.damper_gain": 0.3})
    s = w.controller_settings
    assert s["scheme"] == "damper" and s["solver"] == "sdnn"
    assert s["feedback_gain"] == 50.0 and s["safety_margin"] == 0.05
    assert s["damper_gain"] == 0.3
    # d_a is the margin (no influence_distance), d_s a fifth of it.
    assert s["activation_distance"] == 0.05 and abs(s["stop_distance"] - 0.01) < 1e-15
    assert s["links"] and all(0 < k < len(w.link_names) for k in s["links"])
    assert s["max_joint_acceleration"] is None


# ---- a controller of the user's own ---------------------------------------------------


def test_a_python_pseudo_inverse_keeps_the_paper_circle_on_the_twin(tmp_path):
    w = twin(CIRCLE)
    gain = 50.0  # paper_circle's feedback gain, as tests/controllers.rs takes it
    seen = []

    def pseudo_inverse(m, g):
        seen.append(m["time"])
        re = m["link_positions"][w.tip]
        j = w.jacobian(m["joint_positions"], w.tip, re)
        v = g["velocity"] + gain * (g["position"] - re)
        return j.T @ np.linalg.solve(j @ j.T, v)

    out = tmp_path / "pinv"
    r = clearance.run(w, controller=pseudo_inverse, out=out)
    s = r.summary
    assert s["controller"] == "python"
    assert s["max_tracking_error"] < 1e-3, s["max_tracking_error"]
    assert s["task"]["kept"]
    assert len(seen) == s["steps"] and seen[0] == 0.0
    assert set(r.trace["status"][1:]) == {"no_qp"}
    assert json.loads((out / "summary.json").read_text()) == s
    # no avoidance: it comes closer to the obstacles than the paper's scheme lets it
    qp = clearance.run(w).summary
    assert s["min_clearance"]["overall"] < qp["min_clearance"]["overall"]


def test_a_held_python_controller_is_hit_by_the_crossing_ball():
    s = clearance.run(twin(CROSSING), controller=hold).summary
    assert s["collision_free"] is False
    assert s["first_contact"]["obstacle"] == "crosser"
    assert s["outcome"] != "safe"


def test_a_controller_sees_the_sensed_snapshot_of_latency_steps_ago():
    w = twin(CROSSING, **{"sim.duration": 0.1, "sim.latency_steps": 3})
    stamps = []

    def probe(m, g):
        stamps.append(m["time"])
        return np.zeros(w.dof)

    clearance.run(w, controller=probe)
    want = [max(0.0, k * w.dt - 3 * w.dt) for k in range(20)]
    assert np.allclose(stamps, want)


class Boom(Exception):
    pass


@pytest.mark.parametrize(
    "bad, error, match",
    [
        (lambda m, g: np.zeros(3), ValueError, "expected 7 joint rates.*got 3"),
        (lambda m, g: np.full(7, np.inf), ValueError, "joint rate 0 is inf"),
        (lambda m, g: "fast", ValueError, "not an array of numbers|1-D"),
        (lambda m, g: (_ for _ in ()).throw(Boom("my controller broke")), Boom, "my controller broke"),
    ],
)
def test_a_failing_controller_raises_and_writes_no_run_folder(tmp_path, bad, error, match):
    w = twin(CROSSING)
    calls = []

    def late(m, g):
        calls.append(m["time"])
        return hold(m, g) if len(calls) < 50 else bad(m, g)

    out = tmp_path / "never"
    with pytest.raises(error, match=match):
        clearance.run(w, controller=late, out=out)
    assert len(calls) == 50, "the run stops at the first bad answer"
    assert not out.exists()
    # into a folder that exists: nothing is left in it
    there = tmp_path / "there"
    there.mkdir()
    with pytest.raises(error):
        clearance.run(w, controller=late, out=there)
    assert list(there.iterdir()) == []
    with pytest.raises(error):
        clearance.run(w, controller=bad)


def test_a_controller_with_the_wrong_signature_raises_type_error():
    with pytest.raises(TypeError):
        clearance.run(twin(CROSSING), controller=lambda m: np.zeros(7))


def example(name):
    """A module of python/examples, imported."""
    import importlib.util

    path = ROOT / "python" / "examples" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_damper_example_keeps_the_forearm_clear_of_the_crossing_ball():
    pytest.importorskip("quadprog")  # CI installs it; the example needs it
    import sys

    path = ROOT / "python" / "examples" / "damper_numpy.py"
    p = subprocess.run([sys.executable, str(path), "kinematic"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    first = p.stdout.splitlines()[0]
    assert first.startswith("kinematic, numpy damper: collision free True"), p.stdout
    assert "0 held steps, outcome avoided" in first, p.stdout


def commanded(result, dof):
    """Every step's commanded rates, unrounded, checked against trace.csv's (rounded)."""
    cols = [c for c in result.trace if c.startswith("qdot_cmd[")]
    assert len(cols) == dof
    # Row 0 is the t = 0 state, before any command.
    printed = np.column_stack([result.trace[c][1:] for c in cols])
    assert result.commanded.shape == printed.shape
    assert np.max(np.abs(result.commanded - printed)) <= 5e-10 + 1e-15  # 9 decimals printed
    return result.commanded


def test_the_numpy_damper_reproduces_the_built_in_damper_step_by_step_on_crossing():
    pytest.importorskip("quadprog")
    world = twin(CROSSING, **{"controller.scheme": "damper"})
    damper = example("damper_numpy").make_damper(world)
    mine = clearance.run(world, controller=damper)
    builtin = clearance.run(world)
    b, m = builtin.summary, mine.summary
    # The rows were active (the ball came within the damper's reach) and the built-in QP
    # was solved every step: the two controllers posed the same QPs.
    reach = world.controller_settings["activation_distance"]
    assert b["min_clearance"]["overall"] < reach
    unsolved = ("infeasible_steps", "not_converged_steps", "not_built_steps", "fallback_steps")
    assert all(b[k] == 0 for k in unsolved), {k: b[k] for k in unsolved}
    assert damper.held == []
    ours, theirs = commanded(mine, world.dof), commanded(builtin, world.dof)
    assert ours.shape == theirs.shape == (b["steps"], world.dof)
    assert np.max(np.abs(ours - theirs)) <= 1e-6
    for key in ("collision_free", "outcome", "first_contact"):
        assert m[key] == b[key], key
    assert m["task"]["kept"] == b["task"]["kept"]
    assert abs(m["min_clearance"]["overall"] - b["min_clearance"]["overall"]) < 1e-6


# ---- stress --------------------------------------------------------------------------

STRESS = WORLDS / "stress_fast.toml"
# A record's timing fields differ from run to run; the rest is deterministic.
RECORD_TIMING = {"wall_time", "control_time_us", "measure_time_us"}


def records_untimed(records):
    return [{k: v for k, v in r.items() if k not in RECORD_TIMING} for r in records]


def figures_untimed(x):
    """comparison.json without its timing figures (control_time_p50_us, …): wall clock."""
    if isinstance(x, dict):
        return {k: figures_untimed(v) for k, v in x.items() if not k.startswith("control_time")}
    if isinstance(x, list):
        return [figures_untimed(v) for v in x]
    return x


def read_records(path):
    rows = [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]
    return sorted(rows, key=lambda r: r["seed"])


def short_stress(**sets):
    return clearance.load(STRESS, set={"sim.engine": "kinematic", "sim.duration": 1.0, **sets})


def last_cells_dropped(markdown):
    """comparison.md with each table row's last cell (the control-step times, wall clock,
    in the main table) left out, on both sides alike."""
    import re

    return [re.sub(r"\|[^|]*\|$", "|", line) for line in markdown.splitlines()]


def test_stress_gives_the_command_lines_records_and_comparison(tmp_path):
    sets = ["--set", "sim.engine=kinematic", "--set", "sim.duration=1.0"]
    code, _, err = cli(
        "stress", str(STRESS), "--runs", "6", "--jobs", "2", "--out", str(tmp_path / "cli"),
        "--vary", "controller.scheme=inequality,damper", *sets,
    )
    assert code == 0, err
    r = clearance.stress(
        short_stress(), runs=6, jobs=2, out=tmp_path / "py",
        vary={"controller.scheme": ["inequality", "damper"]},
    )
    assert sorted(r.variants) == sorted(p.name for p in (tmp_path / "cli").iterdir() if p.is_dir())
    for name, v in r.variants.items():
        assert [x["seed"] for x in v.records] == list(range(5000, 5006))
        theirs = read_records(tmp_path / "cli" / name / "runs.jsonl")
        assert records_untimed(v.records) == records_untimed(theirs), name
        assert v.summary == json.loads((tmp_path / "cli" / name / "summary.json").read_text())
    theirs = json.loads((tmp_path / "cli" / "comparison.json").read_text())
    assert figures_untimed(r.comparison) == figures_untimed(theirs)
    assert "control_time_p50_us" in json.dumps(theirs)  # what was left out is there
    md = (tmp_path / "cli" / "comparison.md").read_text()
    assert last_cells_dropped(r.comparison_markdown) == last_cells_dropped(md)


def test_a_one_folder_stress_is_the_command_lines_and_refuses_a_second_sweep_into_it(tmp_path):
    code, _, err = cli(
        "stress", str(STRESS), "--runs", "3", "--out", str(tmp_path / "cli"),
        "--set", "sim.engine=kinematic", "--set", "sim.duration=1.0",
    )
    assert code == 0, err
    r = clearance.stress(short_stress(), runs=3, jobs=1, out=tmp_path / "py")
    assert records_untimed(r.records) == records_untimed(read_records(tmp_path / "cli" / "runs.jsonl"))
    assert r.comparison is None
    with pytest.raises(ValueError, match="pass --resume"):
        clearance.stress(short_stress(), runs=3, jobs=1, out=tmp_path / "py")
    again = clearance.stress(short_stress(), runs=5, jobs=1, out=tmp_path / "py2")
    assert len(again.records) == 5


def test_a_python_controller_in_a_sweep_is_judged_as_the_built_in_scheme_it_re_writes(tmp_path):
    pytest.importorskip("quadprog")
    world = short_stress(**{"controller.scheme": "damper"})
    damper = example("damper_numpy").make_damper(world)
    r = clearance.stress(
        world, runs=8, jobs=2, out=tmp_path / "s",
        vary={"controller.scheme": ["damper"]}, controllers={"numpy_damper": damper},
    )
    assert sorted(r.variants) == ["numpy_damper", "scheme-damper"]
    mine, builtin = r.variants["numpy_damper"], r.variants["scheme-damper"]
    assert mine.controller == "numpy_damper" and builtin.controller is None
    assert [x["seed"] for x in mine.records] == [x["seed"] for x in builtin.records]
    matched = 0
    for a, b in zip(mine.records, builtin.records):
        assert a["ok"] and b["ok"], (a.get("error"), b.get("error"))
        assert a["params"] == b["params"]
        # The numpy damper re-writes the built-in QP and its first safe action (best-effort
        # tracking), not the later ones (avoidance only, the relaxed QP): where the
        # built-in controller needed those, the two differ (seed 5005: the built-in one
        # avoided the ball in its relaxed QP, the numpy one held and was hit).
        t = b["safe_action_time"]
        if t.get("avoid", 0) == t.get("relax", 0) == t.get("hold", 0) == 0:
            assert (a["collision_free"], a["outcome"], a["task_kept"]) == (
                b["collision_free"], b["outcome"], b["task_kept"]), a["seed"]
            assert abs(a["min_clearance"] - b["min_clearance"]) < 1e-6, a["seed"]
            assert a["infeasible_steps"] == 0  # it poses no QP of the testbed's
            matched += b["outcome"] != "untested"
    assert matched >= 3
    names = [v["name"] for v in r.comparison["variants"]]
    assert sorted(names) == ["numpy_damper", "scheme-damper"]
    assert "numpy_damper" in r.comparison_markdown
    ident = json.loads((tmp_path / "s" / "numpy_damper" / "sweep.json").read_text())
    assert ident["controllers"] == ["numpy_damper"]


def test_a_python_controllers_sweep_on_two_jobs_matches_it_run_serially(tmp_path):
    pytest.importorskip("quadprog")
    world = short_stress(**{"controller.scheme": "damper"})
    damper = example("damper_numpy").make_damper(world)
    runs = int(os.environ.get("CLEARANCE_SWEEP_RUNS", "200"))
    two = clearance.stress(world, runs=runs, jobs=2, out=tmp_path / "two", controllers={"d": damper})
    one = clearance.stress(world, runs=runs, jobs=1, out=tmp_path / "one", controllers={"d": damper})
    a, b = two.variants["d"].records, one.variants["d"].records
    assert len(a) == len(b) == runs
    assert records_untimed(a) == records_untimed(b)


def test_a_failing_controller_stops_the_sweep_and_leaves_only_whole_records(tmp_path):
    calls = []

    def flaky(m, goal):
        calls.append(m["time"])
        if len(calls) > 300:
            raise RuntimeError("controller broke")
        return np.zeros_like(m["joint_positions"])

    with pytest.raises(RuntimeError, match="controller broke"):
        clearance.stress(short_stress(), runs=4, jobs=1, out=tmp_path / "s", controllers={"f": flaky})
    records = read_records(tmp_path / "s" / "f" / "runs.jsonl")
    # 200 steps a run: the first run finished, the second broke and left no record.
    assert [r["seed"] for r in records] == [5000]
    with pytest.raises(ValueError, match="controller name"):
        clearance.stress(short_stress(), runs=1, out=tmp_path / "t", controllers={"a/b": hold})
    with pytest.raises(clearance.WorldError, match="no \\[stress\\] table"):
        clearance.stress(twin(CROSSING), runs=1, out=tmp_path / "u")


def test_the_sweep_and_plot_examples_run(tmp_path):
    pytest.importorskip("quadprog")
    import sys

    examples = ROOT / "python" / "examples"
    p = subprocess.run(
        [sys.executable, str(examples / "sweep_compare.py"), "4", "kinematic", str(tmp_path / "s")],
        capture_output=True, text=True,
    )
    assert p.returncode == 0, p.stderr
    assert "numpy_damper" in p.stdout and "scheme-damper" in p.stdout
    assert (tmp_path / "s" / "comparison.md").read_text() in p.stdout
    pytest.importorskip("matplotlib")
    png = tmp_path / "c.png"
    p = subprocess.run(
        [sys.executable, str(examples / "plot_clearance.py"), str(png), "kinematic"],
        capture_output=True, text=True,
    )
    assert p.returncode == 0, p.stderr
    import matplotlib.image

    assert matplotlib.image.imread(png).shape[:2] == (600, 840)
    lines = p.stdout.splitlines()
    assert lines[0].startswith("built-in damper: collision free True")
    assert lines[2].startswith("no avoidance: collision free False")


def readme_python_blocks():
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## From Python\n", 1)[1].split("\n## ", 1)[0]
    return [b.split("```", 1)[0] for b in section.split("```python\n")[1:]]


def test_the_readmes_python_examples_run_as_written(tmp_path):
    pytest.importorskip("quadprog")
    import sys

    blocks = readme_python_blocks()
    assert len(blocks) >= 2
    # As a user would run them from the checkout: its worlds, robots and examples at hand,
    # the output folders in a scratch folder.
    for name in ("worlds", "urdf", "robots"):
        (tmp_path / name).symlink_to(ROOT / name)
    env = {**os.environ, "PYTHONPATH": str(ROOT / "python" / "examples")}
    for k, code in enumerate(blocks):
        p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                           capture_output=True, text=True)
        assert p.returncode == 0, f"block {k}:\n{code}\n{p.stderr}"
        assert p.stdout.strip(), f"block {k} printed nothing"
    assert (tmp_path / "out" / "pinv" / "summary.json").exists()
    assert (tmp_path / "out" / "py-sweep" / "comparison.md").exists()


def test_ctrl_c_stops_a_sweep_and_leaves_only_whole_records(tmp_path):
    import signal

    calls = []

    def interrupted(m, goal):
        calls.append(m["time"])
        if len(calls) == 250:  # in the second run (200 steps a run)
            signal.raise_signal(signal.SIGINT)
        return np.zeros_like(m["joint_positions"])

    with pytest.raises(KeyboardInterrupt):
        clearance.stress(short_stress(), runs=20, jobs=1, out=tmp_path / "s",
                         controllers={"c": interrupted})
    records = read_records(tmp_path / "s" / "c" / "runs.jsonl")
    # The main thread looks every 50 ms: a few short runs (10 ms each) may finish after
    # the signal, then the sweep stops, its lines whole.
    seeds = [r["seed"] for r in records]
    assert 1 <= len(seeds) < 20 and seeds == list(range(5000, 5000 + len(seeds)))
    assert all(r["ok"] for r in records)
    assert len(calls) < 200 * 20
    with pytest.raises(ValueError, match="own files"):
        clearance.stress(short_stress(), runs=1, out=tmp_path / "t",
                         controllers={"comparison.json": hold})


def test_the_mujoco_engine_from_python_gives_the_command_lines_summary(tmp_path):
    # Only a package built with the feature has the engine (MATURIN_PEP517_ARGS="--features
    # mujoco"); CI builds one and demands this test with CLEARANCE_REQUIRE_MUJOCO=1.
    try:
        world = clearance.load(CROSSING, set={"sim.engine": "mujoco", "sim.duration": 2.0})
    except clearance.WorldError as e:
        assert "no MuJoCo engine" in str(e)
        if os.environ.get("CLEARANCE_REQUIRE_MUJOCO") == "1":
            pytest.fail(f"this package has no MuJoCo engine: {e}")
        pytest.skip("this package was built without the feature mujoco")
    r = clearance.run(world)
    assert r.summary["engine"] == "mujoco" and r.summary["collision_free"] is True
    code, _, err = cli("run", str(CROSSING), "--set", "sim.engine=mujoco", "--set",
                       "sim.duration=2.0", "--out", str(tmp_path / "c"))
    if code == 2 and "no MuJoCo engine" in err:
        if os.environ.get("CLEARANCE_REQUIRE_MUJOCO") == "1":
            pytest.fail(f"the command line has no MuJoCo engine: {err}")
        pytest.skip("the command line was built without the feature mujoco")
    assert code == 0, err
    theirs = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert untimed(r.summary) == untimed(theirs)
    sim = clearance.Sim(world)
    sim.step(np.zeros(world.dof))
    assert sim.summary()["engine"] == "mujoco"
