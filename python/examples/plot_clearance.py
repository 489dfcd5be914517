"""Clearance and tracking error over time of the built-in damper and the numpy one
(damper_numpy.py) on worlds/crossing.toml, drawn with matplotlib into a PNG (no Jupyter).

    pip install ./python quadprog matplotlib
    python python/examples/plot_clearance.py [OUT.png] [ENGINE]

The figures come from the trace of each run (``result.trace``, one numpy array a column
of trace.csv): ``clearance_crosser`` is the ball's clearance from the simulated arm and
``tracking_error`` the tool's distance from its goal, both measured on the simulated
bodies; the damper's stop distance d_s and activation distance d_a are drawn for scale.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt

import clearance

sys.path.insert(0, str(Path(__file__).resolve().parent))
from damper_numpy import make_damper  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("crossing_clearance.png")
    engine = sys.argv[2] if len(sys.argv) > 2 else "kinematic"
    world = clearance.load(
        ROOT / "worlds" / "crossing.toml",
        set={"sim.engine": engine, "controller.scheme": "damper"},
    )
    runs = {
        "built-in damper": clearance.run(world),
        "numpy damper": clearance.run(world, controller=make_damper(world)),
        "no avoidance": clearance.run(clearance.load(
            ROOT / "worlds" / "crossing.toml",
            set={"sim.engine": engine, "controller.scheme": "none"},
        )),
    }
    s = world.controller_settings
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    styles = {"built-in damper": "-", "numpy damper": "--", "no avoidance": ":"}
    for name, r in runs.items():
        t = r.trace["time"]
        top.plot(t, 1e3 * r.trace["clearance_crosser"], styles[name], label=name)
        bottom.plot(t, 1e3 * r.trace["tracking_error"], styles[name], label=name)
    for d, label in ((s["stop_distance"], "d_s"), (s["activation_distance"], "d_a")):
        top.axhline(1e3 * d, color="grey", linewidth=0.8)
        top.annotate(label, (0, 1e3 * d), textcoords="offset points", xytext=(2, 2), color="grey")
    top.axhline(0, color="black", linewidth=0.8)
    top.set_ylabel("ball clearance [mm]")
    top.legend(loc="upper right")
    bottom.set_ylabel("tracking error [mm]")
    bottom.set_xlabel("time [s]")
    bottom.set_yscale("symlog", linthresh=1e-3)
    fig.suptitle(f"crossing, {engine}: judged on the simulated bodies")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    for name, r in runs.items():
        m = r.summary
        print(f"{name}: collision free {m['collision_free']}, min clearance "
              f"{1e3 * m['min_clearance']['overall']:.2f} mm")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
