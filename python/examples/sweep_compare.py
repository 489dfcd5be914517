"""A sweep of the numpy damper (damper_numpy.py) against the built-in schemes on the same
seeds of worlds/stress_fast.toml, with the comparison table the command line writes.

    pip install ./python quadprog
    python python/examples/sweep_compare.py [RUNS] [ENGINE] [OUT]

Every seed's scenario (1-4 fast or thrown obstacles around the paper's circle) runs once
per variant: the built-in eq. (5) and damper schemes (``vary``, as ``--vary
controller.scheme=inequality,damper``) and the Python controller (``controllers``). The
records go to OUT/<variant>/runs.jsonl and the comparison to OUT/comparison.{json,md}:
contact rates with Wilson intervals per speed band, paired against the first variant.
"""

import sys
from pathlib import Path

import clearance
from damper_numpy import make_damper

ROOT = Path(__file__).resolve().parents[2]


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 50
    engine = sys.argv[2] if len(sys.argv) > 2 else "kinematic"
    out = Path(sys.argv[3]) if len(sys.argv) > 3 else Path("out") / "python-sweep"
    world = clearance.load(
        ROOT / "worlds" / "stress_fast.toml",
        set={"sim.engine": engine, "controller.scheme": "damper"},
    )
    result = clearance.stress(
        world,
        runs=runs,
        out=out,
        vary={"controller.scheme": ["inequality", "damper"]},
        controllers={"numpy_damper": make_damper(world)},
    )
    print(result.comparison_markdown)
    for name, v in result.variants.items():
        collided = sum(1 for r in v.records if r["ok"] and not r["collision_free"])
        print(f"{name}: {collided}/{len(v.records)} runs touched an obstacle")
    print(f"wrote {out}/comparison.json and comparison.md")


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
