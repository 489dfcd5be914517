"""The cost of a Python controller in the loop: steps per second of the paper world
(worlds/paper_circle.toml, 10 s at dt 5 ms: 2000 steps) on the kinematic twin and on
Rapier, with the built-in QP controller, with a trivial Python controller (constant
rates) handed to ``run``, and stepped from Python with ``Sim.measure`` / ``Sim.step``.

    pip install ./python
    python python/benches/stepping.py [REPEATS]

Each figure is the best of REPEATS runs (default 5) of the whole run, wall clock; a
benchmark, not a test: nothing here is asserted.
"""

import sys
import time
from pathlib import Path

import numpy as np

import clearance

ROOT = Path(__file__).resolve().parents[2]


def best(f, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    for engine in ("kinematic", "rapier"):
        world = clearance.load(ROOT / "worlds" / "paper_circle.toml", set={"sim.engine": engine})
        steps = round(world.duration / world.dt)
        still = np.zeros(world.dof)

        def trivial(m, goal):
            return still

        def stepped():
            sim = clearance.Sim(world)
            while not sim.finished:
                sim.measure()
                sim.step(still)
            sim.summary()

        rows = {
            "built-in QP controller, clearance.run": lambda: clearance.run(world),
            "trivial Python controller, clearance.run": lambda: clearance.run(world, controller=trivial),
            "trivial, stepped: Sim.measure + Sim.step": stepped,
        }
        for what, f in rows.items():
            t = best(f, repeats)
            print(f"{engine:9s}  {what:44s} {steps / t:9.0f} steps/s  ({1e3 * t:7.1f} ms a run)")


if __name__ == "__main__":
    main()
