"""The built-in velocity-damper scheme written again in Python (numpy + quadprog), run in
the loop on worlds/crossing.toml and judged on the simulated bodies as the built-in one is.

    pip install ./python quadprog
    python python/examples/damper_numpy.py [kinematic|rapier]

Each control period it poses the QP the built-in controller poses with
``controller.scheme = "damper"`` (src/scheme/damper.rs, src/control/qp_controller.rs):

    minimize ½‖θ̇‖²  s.t.  Je θ̇ = ṙe,  nᵀ (Jc θ̇ − vO) ≥ −k (d − d_s),  l ≤ θ̇ ≤ u

with ṙe = ṙd + K (rd − re) (the feedback capped at ``max_task_speed``), one damper row
(Faverjon & Tournassoud 1987) for every sensed pair of a checked link closer than the
activation distance d_a, k = min(ξ / (d_a − d_s), 1/dt) (the discrete-time cap), and the
bounds the world's ``rate_bounds`` gives. When it is infeasible, the first safe action the
built-in controller takes: best-effort tracking, ½‖Je θ̇ − ṙe‖² + ½λ‖θ̇‖² under the same
rows and bounds; then hold. The QP is strictly convex, so its answer is unique: quadprog's
and the built-in SDNN's agree to the solvers' accuracy (python/tests checks 1e-6 rad/s on
every step). The controller sees only the sensed measurement, never the judge's contacts.
"""

import sys
from pathlib import Path

import numpy as np
import quadprog

import clearance

ROOT = Path(__file__).resolve().parents[2]


def make_damper(world):
    """A controller ``(measurement, goal) -> rates`` posing the built-in damper's QP for
    ``world`` (its settings from ``world.controller_settings``); its ``held`` list gets the
    times of the steps it had to hold."""
    s = world.controller_settings
    n, tip, dt = world.dof, world.tip, world.dt
    gain, cap = s["feedback_gain"], s["max_task_speed"]
    d_a, d_s = s["activation_distance"], s["stop_distance"]
    rate = min(s["damper_gain"] / (d_a - d_s), 1.0 / dt)  # k [1/s]
    links = set(s["links"])
    use_vo = s["obstacle_velocity"]

    def controller(m, goal):
        q = m["joint_positions"]
        re = m["link_positions"][tip]
        je = world.jacobian(q, tip)
        feedback = gain * (goal["position"] - re)
        speed = np.linalg.norm(feedback)
        if speed > cap:
            feedback *= cap / speed
        v = goal["velocity"] + feedback
        rows, lows = [], []
        p = m["pairs"]
        for k in range(len(p["distance"])):
            if p["distance"][k] >= d_a or int(p["link"][k]) not in links:
                continue
            normal = p["normal"][k]
            size = np.linalg.norm(normal)
            if size <= 1e-12:
                continue
            normal = normal / size
            row = normal @ world.jacobian(q, int(p["link"][k]), p["point1"][k])
            if np.linalg.norm(row) <= 1e-9:  # no joint moves the point along n
                continue
            vo = p["obstacle_velocity"][k] if use_vo else np.zeros(3)
            rows.append(row)
            lows.append(-rate * (p["distance"][k] - d_s) + normal @ vo)
        lower, upper = world.rate_bounds(q)
        # quadprog: minimize ½xᵀGx − aᵀx subject to Cᵀx ≥ b, the first meq rows equalities.
        ineq = np.vstack(rows + [np.eye(n), -np.eye(n)])
        bounds = np.concatenate([np.array(lows), lower, -upper])
        try:
            c = np.vstack([je, ineq]).T
            return quadprog.solve_qp(np.eye(n), np.zeros(n), c, np.concatenate([v, bounds]), 3)[0]
        except ValueError:
            pass
        try:  # best-effort tracking under the same rows and bounds
            lam = s["best_effort_damping"]
            return quadprog.solve_qp(je.T @ je + lam * np.eye(n), je.T @ v, ineq.T, bounds)[0]
        except ValueError:
            controller.held.append(m["time"])
            return np.zeros(n)

    controller.held = []
    return controller


def main():
    engine = sys.argv[1] if len(sys.argv) > 1 else "kinematic"
    world = clearance.load(
        ROOT / "worlds" / "crossing.toml",
        set={"sim.engine": engine, "controller.scheme": "damper"},
    )
    damper = make_damper(world)
    s = clearance.run(world, controller=damper).summary
    print(
        f"{engine}, numpy damper: collision free {s['collision_free']}, min clearance "
        f"{1e3 * s['min_clearance']['overall']:.2f} mm, max tracking error "
        f"{1e3 * s['max_tracking_error']:.3f} mm, {len(damper.held)} held steps, "
        f"outcome {s['outcome']}"
    )
    b = clearance.run(world).summary
    print(
        f"{engine}, built-in damper: collision free {b['collision_free']}, min clearance "
        f"{1e3 * b['min_clearance']['overall']:.2f} mm, max tracking error "
        f"{1e3 * b['max_tracking_error']:.3f} mm, outcome {b['outcome']}"
    )


if __name__ == "__main__":
    main()
