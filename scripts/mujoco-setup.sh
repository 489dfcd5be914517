#!/usr/bin/env bash
# Fetches the MuJoCo C library the `mujoco` cargo feature links to (mujoco-rs 7.0.0 is
# built for MuJoCo 3.17.0) from the `mujoco` wheel on PyPI (the one source reachable here:
# the wheel ships libmujoco.so), into DIR (default: .mujoco/ in the checkout), and prints
# the lines a shell needs to build and run with the feature:
#
#     eval "$(scripts/mujoco-setup.sh)"
#     cargo test --release --features mujoco
#
# MuJoCo is Apache-2.0 (Google DeepMind); the wheel's licence file is kept beside the
# library. Needs python3 with pip; idempotent (a second call reuses the folder).
set -euo pipefail

version=3.17.0
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="${1:-$root/.mujoco}"
lib="$dir/lib"
if [ ! -e "$lib/libmujoco.so.$version" ]; then
    mkdir -p "$lib" "$dir/wheel"
    python3 -m pip download --quiet --no-deps --only-binary=:all: \
        --dest "$dir/wheel" "mujoco==$version" >&2
    wheel="$(ls "$dir"/wheel/mujoco-"$version"-*.whl | head -n 1)"
    python3 - "$wheel" "$lib" "$version" <<'PY'
import sys, zipfile
wheel, lib, version = sys.argv[1:4]
with zipfile.ZipFile(wheel) as z:
    names = z.namelist()
    so = f"mujoco/libmujoco.so.{version}"
    if so not in names:
        sys.exit(f"{wheel}: no {so} in the wheel")
    with open(f"{lib}/libmujoco.so.{version}", "wb") as f:
        f.write(z.read(so))
    for n in names:
        if n.endswith("/LICENSE") or n.endswith("LICENSE.txt") or n.endswith("/licenses/LICENSE"):
            with open(f"{lib}/LICENSE", "wb") as f:
                f.write(z.read(n))
            break
PY
    ln -sf "libmujoco.so.$version" "$lib/libmujoco.so"
fi
echo "export MUJOCO_DYNAMIC_LINK_DIR=\"$lib\""
echo "export LD_LIBRARY_PATH=\"$lib\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}\""
