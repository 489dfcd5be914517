"""Type stubs of the clearance package: worlds, runs, stepping, Python controllers."""

import os
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
PathLike = Union[str, os.PathLike[str]]
Measurement = dict[str, Any]
Goal = dict[str, Any]
Controller = Callable[[Measurement, Goal], npt.ArrayLike]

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

class WorldError(Exception):
    """A world file or override is wrong; ``str(e)`` is the command line's located message."""

    location: str
    """``file:line:column`` (or just the file)."""
    detail: str
    """What was found and what was expected."""

class World:
    """A loaded world: robot, obstacles, task, controller and simulation settings."""

    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def link_names(self) -> list[str]: ...
    @property
    def tip(self) -> int: ...
    @property
    def obstacle_names(self) -> list[str]: ...
    @property
    def dt(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def engine(self) -> str: ...
    @property
    def controller_settings(self) -> dict[str, Any]:
        """The built-in controller's settings: scheme, solver, feedback_gain, max_task_speed,
        max_task_angular_speed, links (checked), self_collision, max_joint_acceleration,
        best_effort_damping, safety_margin, obstacle_velocity, damper_gain,
        activation_distance and stop_distance (resolved for the scheme) [SI units]."""
    def jacobian(
        self, q: npt.ArrayLike, link: Union[int, str], point: Optional[npt.ArrayLike] = None
    ) -> Array:
        """The 3×n Jacobian of ``point`` (the link's origin when None) on ``link`` at ``q``."""
    def rate_bounds(self, q: npt.ArrayLike) -> tuple[Array, Array]:
        """(lower, upper) joint-rate bounds at ``q``."""

def toml_literal(value: Any) -> str:
    """The TOML literal of a Python value (bool, int, float, str, list, dict)."""

def load(path: PathLike, set: Optional[Mapping[str, Any]] = None) -> World:
    """Loads a world file with ``--set``-style overrides; raises ``WorldError``."""

class RunResult:
    """A finished run."""

    summary: dict[str, Any]
    """summary.json as a dict."""
    trace: dict[str, np.ndarray]
    """trace.csv, one array a column (float64, or str for text columns)."""
    events: list[dict[str, Any]]
    """events.jsonl, one dict an event."""
    commanded: Optional[Array]
    """Every step's commanded joint rates as computed, (steps, n): trace.csv's qdot_cmd
    columns before rounding."""
    def __init__(
        self,
        summary_json: str,
        trace: Union[str, dict[str, np.ndarray]],
        events_jsonl: str,
        commanded: Optional[Array] = None,
    ) -> None: ...
    def trace_frame(self) -> Any:
        """The trace as a pandas DataFrame (needs pandas)."""

def run(
    world: World,
    engine: Optional[str] = None,
    out: Optional[PathLike] = None,
    controller: Optional[Controller] = None,
) -> RunResult:
    """Runs the world to its end (with ``controller`` in the loop when given; into ``out``
    when given) and judges it on the simulated bodies."""

class Variant:
    """One folder of a sweep."""

    name: str
    sets: list[str]
    controller: Optional[str]
    """The user's controller's name; None for the built-in one."""
    records: list[dict[str, Any]]
    """runs.jsonl, a dict a seed, in seed order."""
    summary: dict[str, Any]
    """summary.json as a dict."""

class StressResult:
    """A finished sweep."""

    out: str
    variants: dict[str, Variant]
    comparison: Optional[dict[str, Any]]
    """comparison.json as a dict (None for a sweep of one folder)."""
    comparison_markdown: Optional[str]
    @property
    def records(self) -> list[dict[str, Any]]:
        """The records of a sweep of one folder."""

def stress(
    world: World,
    runs: int = 100,
    vary: Optional[Mapping[str, Sequence[Any]]] = None,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
    controllers: Optional[Mapping[str, Controller]] = None,
    resume: bool = False,
) -> StressResult:
    """Runs the world's [stress] family as ``clearance stress`` does (``vary`` as ``--vary``),
    with each of ``controllers`` as one more variant; the comparison over the folders."""

class Sim:
    """A world run step by step."""

    world: World
    def __init__(self, world: World, engine: Optional[str] = None) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def finished(self) -> bool: ...
    def measure(self) -> Measurement:
        """The sensed measurement a controller sees now."""
    def goal(self) -> Goal:
        """The task's goal at the present time."""
    def jacobian(self, link: Union[int, str], point: Optional[npt.ArrayLike] = None) -> Array:
        """The 3×n Jacobian at the sensed joint positions."""
    def rate_bounds(self) -> tuple[Array, Array]:
        """(lower, upper) joint-rate bounds at the sensed joint positions."""
    def step(self, joint_rates: npt.ArrayLike) -> dict[str, Any]:
        """Advances one control period; ValueError for bad rates (nothing advanced)."""
    def move_obstacle(
        self,
        obstacle: Union[int, str],
        position: npt.ArrayLike,
        velocity: Optional[npt.ArrayLike] = None,
    ) -> None:
        """Steers a kinematic obstacle: at ``position`` now, moving at ``velocity`` on."""
    def set_goal(self, position: npt.ArrayLike, velocity: Optional[npt.ArrayLike] = None) -> None:
        """From now on the goal is ``position`` moving at ``velocity``."""
    def summary(self) -> dict[str, Any]:
        """Ends the run; its summary, judged as ``run`` judges."""
