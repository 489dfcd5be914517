#!/usr/bin/env python3
"""Writes tests/fixtures/panda_mass_matrix.txt: the Panda's joint-space inertia from
Pinocchio's CRBA on the full URDF tree (both finger links included, their prismatic
joints locked at 0), at five fixed configurations, for tests/arms.rs to compare with
Robot::mass_matrix.

Needs Pinocchio's Python bindings (the PyPI package `pin`); run from anywhere:
    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install pin
    /tmp/venv/bin/python scripts/panda_crba.py
"""
import hashlib
import pathlib

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF = ROOT / "robots/panda/panda.urdf"
OUT = ROOT / "tests/fixtures/panda_mass_matrix.txt"

# Within the joint limits; the first is Franka's ready pose.
CONFIGS = [
    [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483],
    [0.3, -0.5, 0.2, -1.8, 0.4, 1.2, -0.6],
    [-1.2, 0.8, -0.9, -2.4, 1.5, 2.8, 1.9],
    [2.5, -1.5, 2.0, -0.5, -2.2, 0.3, -2.5],
    [-2.0, 1.3, 1.1, -2.9, -1.0, 3.5, 0.8],
]
ARM = [f"panda_joint{k}" for k in range(1, 8)]
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]

full = pin.buildModelFromUrdf(str(URDF))  # fixed base; fixed joints become frames
locked = [full.getJointId(n) for n in FINGERS]
model = pin.buildReducedModel(full, locked, pin.neutral(full))  # fingers held at 0
assert [model.names[i] for i in range(1, model.njoints)] == ARM, list(model.names)
data = model.createData()

lines = [
    "# The Franka Panda's joint-space inertia M(q) [kg·m²], for tests/arms.rs.",
    f"# Computed by scripts/panda_crba.py with Pinocchio {pin.__version__} (PyPI `pin`):",
    "# pin.buildModelFromUrdf on robots/panda/panda.urdf (the full tree, both finger links",
    "# included), the two prismatic finger joints locked at 0 with pin.buildReducedModel,",
    "# then pin.crba (upper triangle, mirrored). Joint order panda_joint1 … panda_joint7.",
    f"# panda.urdf sha256 {hashlib.sha256(URDF.read_bytes()).hexdigest()}",
    "# Each block: a line `q` and 7 joint values, then 7 lines `M` and one row each.",
]
for q in CONFIGS:
    m = pin.crba(model, data, np.array(q))
    m = np.triu(m) + np.triu(m, 1).T
    lines.append("q " + " ".join(repr(float(v)) for v in q))
    for row in m:
        lines.append("M " + " ".join(repr(float(v)) for v in row))
OUT.write_text("\n".join(lines) + "\n")
print(f"wrote {OUT}")
