"""Run clearance worlds from Python, step them, and put a controller of your own in the loop.

    import numpy as np
    import clearance

    world = clearance.load("worlds/crossing.toml", set={"sim.duration": 1.0})
    result = clearance.run(world, engine="kinematic")
    print(result.summary["collision_free"], result.trace["time"][-1])

    def hold(measurement, goal):
        return np.zeros(len(measurement["joint_positions"]))

    held = clearance.run(world, controller=hold)   # judged as the built-in one is

A controller sees only the sensed measurement (after the world's latency and noise) and
the task's goal; the verdicts come from the simulated bodies.
"""

from __future__ import annotations

import json
import math
import os
import re
from typing import Any, Callable, Mapping, Optional, Union

import numpy as np

from . import _clearance
from ._clearance import World, WorldError

__all__ = [
    "World",
    "WorldError",
    "Sim",
    "RunResult",
    "StressResult",
    "Variant",
    "load",
    "run",
    "stress",
    "toml_literal",
]

PathLike = Union[str, "os.PathLike[str]"]
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_-]*")


def toml_literal(value: Any) -> str:
    """The TOML literal of a Python value, as a ``--set key=value`` override takes it.

    ``True`` → ``true``, ``3`` → ``3``, ``0.5`` → ``0.5``, a word ``"none"`` → ``none`` (as
    the command line writes it), any other string quoted (``"a b"`` → ``"a b"``), a list →
    an array, a dict → an inline table. Raises ``TypeError`` for anything else.
    """
    if isinstance(value, (np.integer, np.floating, np.bool_)):
        return toml_literal(value.item())
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        # A plain word as the command line writes it (`sim.engine=kinematic`: the
        # override reader takes what is not a TOML value as a string), else quoted.
        if _WORD.fullmatch(value) and value not in ("true", "false", "inf", "nan"):
            return value
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(toml_literal(v) for v in list(value)) + "]"
    if isinstance(value, Mapping):
        items = ", ".join(f"{json.dumps(str(k))} = {toml_literal(v)}" for k, v in value.items())
        return "{ " + items + " }" if items else "{}"
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as a TOML value")


def load(path: PathLike, set: Optional[Mapping[str, Any]] = None) -> World:
    """Loads the world file at ``path``, with ``set`` overrides (``{"sim.engine": "kinematic"}``,
    as the command line's ``--set sim.engine=kinematic``; values become TOML literals).

    Raises ``WorldError`` with the command line's located message (file:line:column: what
    was expected); its ``location`` and ``detail`` attributes hold the two parts.
    """
    sets = [f"{k}={toml_literal(v)}" for k, v in (set or {}).items()]
    return _clearance.load(os.fspath(path), sets)


class RunResult:
    """A finished run: ``summary`` (summary.json as a dict), ``trace`` (trace.csv, a numpy
    array a column), ``events`` (events.jsonl, a dict an event) and ``commanded`` (every
    step's commanded rates, unrounded)."""

    def __init__(
        self, summary_json: str, trace: Union[str, dict], events_jsonl: str, commanded=None
    ):
        #: summary.json as a dict (its keys: docs/outputs.md).
        self.summary: dict = json.loads(summary_json)
        #: trace.csv's columns: a float64 array each, or an array of str for text columns
        #: (given as trace.csv's text, or as its columns already).
        self.trace: dict = _clearance.parse_trace(trace) if isinstance(trace, str) else dict(trace)
        #: events.jsonl: one dict an event.
        self.events: list = [json.loads(line) for line in events_jsonl.splitlines() if line.strip()]
        #: Every step's commanded joint rates as computed, (steps, n) [rad/s or m/s]:
        #: trace.csv's qdot_cmd columns before they were rounded to its printed digits.
        #: Row k is the command of step k + 1: the trace's row k + 1 (its row 0 is t = 0).
        self.commanded: Optional[np.ndarray] = commanded

    def trace_frame(self):
        """The trace as a pandas DataFrame (needs pandas installed)."""
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("trace_frame() needs pandas: pip install pandas") from e
        return pd.DataFrame(self.trace)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"RunResult(world={s.get('world')!r}, engine={s.get('engine')!r}, "
            f"controller={s.get('controller')!r}, outcome={s.get('outcome')!r}, steps={s.get('steps')})"
        )


Controller = Callable[[dict, dict], Any]


def run(
    world: World,
    engine: Optional[str] = None,
    out: Optional[PathLike] = None,
    controller: Optional[Controller] = None,
) -> RunResult:
    """Runs ``world`` to its end and judges it on the simulated bodies.

    ``engine``: "rapier", "kinematic" or "mujoco" (a build with the feature; the world's
    ``[sim] engine`` when None).
    ``out``: a folder to write the run into as ``clearance run --out`` does (trace.csv,
    playback.json, events.jsonl, summary.json, run.json).
    ``controller``: a callable ``(measurement, goal) -> joint rates`` in place of the
    world's QP controller, called once a control period with the sensed measurement (as
    ``Sim.measure()`` gives it) and the goal (as ``Sim.goal()``). An exception in it, or
    rates of the wrong length or not finite, stops the run and is raised here (a
    ``ValueError`` for the rates); no run folder is written.
    """
    texts = _clearance.run(
        world,
        engine=engine,
        out=None if out is None else os.fspath(out),
        controller=controller,
    )
    return RunResult(*texts)


class Variant:
    """One folder of a sweep: ``name`` (its folder), ``sets`` (its ``--set`` overrides),
    ``controller`` (the name of the user's controller in the loop, None for the built-in
    one), ``records`` (runs.jsonl, a dict a seed, in seed order) and ``summary``
    (summary.json as a dict)."""

    def __init__(self, name, sets, controller, runs_jsonl, summary_json):
        self.name: str = name
        self.sets: list = list(sets)
        self.controller: Optional[str] = controller
        records = [json.loads(line) for line in runs_jsonl.splitlines() if line.strip()]
        self.records: list = sorted(records, key=lambda r: r["seed"])
        self.summary: dict = json.loads(summary_json)

    def __repr__(self) -> str:
        return f"Variant({self.name!r}, runs={len(self.records)}, controller={self.controller!r})"


class StressResult:
    """A finished sweep: ``variants`` (one ``Variant`` a folder, by name), and with more than
    one folder ``comparison`` (comparison.json as a dict) and ``comparison_markdown`` (the
    tables of comparison.md); ``out`` is the sweep's folder."""

    def __init__(self, out, variants, comparison):
        self.out: str = out
        self.variants: dict = {v.name: v for v in variants}
        self.comparison: Optional[dict] = None
        self.comparison_markdown: Optional[str] = None
        if comparison is not None:
            self.comparison = json.loads(comparison[0])
            self.comparison_markdown = comparison[1]

    @property
    def records(self) -> list:
        """The records of a sweep of one folder (ValueError when it has several)."""
        if len(self.variants) != 1:
            raise ValueError(f"{len(self.variants)} variants: pick one from .variants")
        return next(iter(self.variants.values())).records

    def __repr__(self) -> str:
        return f"StressResult({self.out!r}, variants={list(self.variants)})"


def stress(
    world: World,
    runs: int = 100,
    vary: Optional[Mapping[str, Any]] = None,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
    controllers: Optional[Mapping[str, Controller]] = None,
    resume: bool = False,
) -> StressResult:
    """Runs the world's ``[stress]`` scenario family, as ``clearance stress`` does: seeds
    ``stress.seed`` to ``stress.seed + runs - 1``, each record appended to ``runs.jsonl`` as its
    run finishes, the same numbers as the command line for the same seeds.

    ``world``: loaded with ``load(path, set=...)`` (the sweep re-loads its file with those
    overrides per variant, as ``--set`` does). ``vary``: ``{"controller.scheme": ["inequality",
    "damper"]}`` as ``--vary controller.scheme=inequality,damper`` (several keys: the cross
    product). ``controllers``: ``{"name": callable}``, each a controller as ``run`` takes it,
    run on every seed's scenario of the world as loaded, one more variant folder named
    ``name``; with controllers and no ``vary`` only the controllers run. With more than one
    folder, ``out`` gets comparison.json and comparison.md comparing them seed by seed (the
    command line draws the comparison figure too). ``jobs``: parallel runs (all cores when
    None); the GIL is released while Rust works, so Python controllers share it call by
    call. ``out``: the sweep's folder (``out/<world name>-stress`` when None, as the command
    line's); ``resume``: skip seeds already recorded there. An exception in a controller (or
    rates of the wrong shape or not finite) stops the sweep and is raised here; no record of
    that seed is written, and records already written stay (``resume=True`` goes on); so does
    Ctrl-C. A controller folder is known by its name: resuming it with another function under
    the same name mixes their records.
    """
    vary_options = [f"{k}={','.join(toml_literal(v) for v in values)}" for k, values in (vary or {}).items()]
    if out is None:
        out = os.path.join("out", f"{world.name}-stress")
    ctrls = list((controllers or {}).items())
    for name, c in ctrls:
        if not callable(c):
            raise TypeError(f"controller {name!r}: expected a callable (measurement, goal) -> rates")
    texts, comparison = _clearance.stress(
        world,
        os.fspath(out),
        runs=runs,
        vary=vary_options,
        jobs=jobs,
        controllers=ctrls,
        resume=resume,
    )
    return StressResult(os.fspath(out), [Variant(*t) for t in texts], comparison)


class Sim:
    """A world run step by step: read ``measure()`` and ``goal()``, send ``step(rates)``,
    and ``summary()`` at the end, judged as a whole run is.

        sim = clearance.Sim(world, engine="kinematic")
        while not sim.finished:
            m = sim.measure()
            sim.step(np.zeros(world.dof))
        print(sim.summary()["collision_free"])
    """

    def __init__(self, world: World, engine: Optional[str] = None):
        self.world = world
        self._sim = _clearance.Sim(world, engine)

    @property
    def time(self) -> float:
        """The simulated time [s]."""
        return self._sim.time

    @property
    def finished(self) -> bool:
        """True once the world's duration was simulated, the run diverged, or ``summary()``
        was taken."""
        return self._sim.finished

    def measure(self) -> dict:
        """The sensed measurement a controller sees now (after latency and noise).

        Keys: ``time``; ``joint_positions``, ``joint_rates`` (n,); ``link_positions`` (L, 3),
        ``link_rotations`` (L, 3, 3); ``obstacle_positions`` (K, 3), ``obstacle_rotations``
        (K, 3, 3); ``range`` (the measuring range [m]); ``pairs``, a dict of arrays, one entry a
        measured link shape–obstacle pair: ``link``, ``shape``, ``obstacle``, ``distance``,
        ``point1`` (on the link), ``point2`` (on the obstacle), ``normal`` (from the obstacle
        toward the link), ``radius``, ``obstacle_velocity``; ``self_pairs`` likewise for
        link–link pairs (``other``, ``other_shape`` instead of the obstacle).
        """
        return self._sim.measure()

    def goal(self) -> dict:
        """The task's goal at the present time: ``position`` (3,), ``velocity`` (3,) and
        ``orientation`` (None when free, else ``rotation`` (3, 3) and ``angular_velocity``)."""
        return self._sim.goal()

    def jacobian(self, link: Union[int, str], point=None) -> np.ndarray:
        """The 3×n Jacobian of ``point`` (world frame; the link's origin when None) carried by
        ``link`` (index or name), at the sensed joint positions."""
        return self._sim.jacobian(link, point)

    def rate_bounds(self):
        """(lower, upper) joint-rate bounds at the sensed joint positions: the velocity
        limits, tightened so one period stays within the position limits."""
        return self._sim.rate_bounds()

    def step(self, joint_rates) -> dict:
        """Advances one control period with ``joint_rates`` (n finite numbers).

        Returns the judged step: ``time``, ``tracking_error``, ``desired``, ``actual``,
        ``clearance`` (one an obstacle), ``contacts`` ((link, obstacle) pairs), ``diverged``.
        Raises ``ValueError`` (nothing advanced) for a wrong length or a NaN, and
        ``RuntimeError`` once the run is finished.
        """
        return self._sim.step(joint_rates)

    def move_obstacle(self, obstacle: Union[int, str], position, velocity=None) -> None:
        """Steers a kinematic obstacle (index or name): from now on at ``position`` [m], moving
        at ``velocity`` [m/s] (still when None), its motion from the world file replaced.
        The next measurement sees it there; the present one stays as measured. The summary
        says ``steered``. ``ValueError`` for a fixed or dynamic body or a non-finite value."""
        self._sim.move_obstacle(obstacle, position, velocity)

    def set_goal(self, position, velocity=None) -> None:
        """From now on the goal is ``position`` [m] moving at ``velocity`` [m/s] (still when
        None), the orientation goal kept; the judge measures tracking against it and the
        summary says ``steered``."""
        self._sim.set_goal(position, velocity)

    def summary(self) -> dict:
        """Ends the run and returns its summary (summary.json's keys), judged as ``run`` judges.
        The controller is named "external"."""
        return json.loads(self._sim.summary_json())

    def __repr__(self) -> str:
        return f"Sim({self.world!r}, finished={self.finished})"
