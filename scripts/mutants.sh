#!/usr/bin/env bash
# Mutation testing of the math with cargo-mutants (slow: not part of CI).
#
#   scripts/mutants.sh                         # the whole scope, group by group
#   scripts/mutants.sh 'src/scheme/**'         # only these files (globs, as --file)
#   scripts/mutants.sh src/qp/problem.rs --list   # options go to cargo mutants as-is
#                                              # (give their values as --opt=value)
#
# The scope, the timeouts and the mutants left out are in .cargo/mutants.toml. The
# files run in four groups, each with the test targets that pin that code:
#   scheme  src/scheme/**                     scheme_rows, hardest_steps (the fast tests)
#   robot   src/robot/{kinematics,dynamics}   robot, hardest_steps
#   qp      src/qp/**                         qp_math, qp_bad_input, scheme_rows
#   solver  src/solver/**                     the library's unit tests (lib), solvers,
#                                             qp_bad_input, qp_math
# Results go to mutants.out/<group>/mutants.out/ (gitignored); the last ones, and the
# mutants that survive on purpose, are in docs/mutants.md. One mutant at a time unless
# MUTANTS_JOBS says otherwise; on a shared machine run it under `nice`.
#
# With CARGO_TARGET_DIR set, the mutated copies build there and reuse the optimized
# dependencies already built for the `mutants` profile (without it every group builds
# them afresh, ~15 min). Cargo gives the copy's crate the same artifacts as the source
# tree's, so do not build the `mutants` profile in the tree while a pass runs: the pass
# could then test an unmutated crate (other profiles, e.g. --release, are safe).
# A target folder copied from one a pass used holds the last mutant's build of the crate,
# and cargo judges freshness by file times: before building the tree with such a copy,
# delete the crate's own artifacts in it (mutants/deps/*clearance*, and its .fingerprint
# and incremental entries), or it may test that mutant instead of the tree.
set -euo pipefail
cd "$(dirname "$0")/.."
set -f # the globs are for cargo mutants, not the shell
version=27.1.0
if ! cargo mutants --version >/dev/null 2>&1; then
    cargo install cargo-mutants --locked --version "$version"
fi

groups=(scheme robot qp solver)
declare -A files=(
    [scheme]='src/scheme/**'
    [robot]='src/robot/kinematics.rs src/robot/dynamics.rs'
    [qp]='src/qp/**'
    [solver]='src/solver/**'
)
declare -A tests=(
    [scheme]='scheme_rows hardest_steps'
    [robot]='robot hardest_steps'
    [qp]='qp_math qp_bad_input scheme_rows'
    [solver]='lib solvers qp_bad_input qp_math'
)
# Optimization of the crate (same profile, same deps): 0 rebuilds in ~5 s. The solver
# group's tests then take ~17 s (tests/network.rs's plain-Euler comparison would take
# 45 s more: it is left to CI); at opt-level 1 they take 3 s but each build ~30 s.
declare -A opt_level=([scheme]=0 [robot]=0 [qp]=0 [solver]=${MUTANTS_SOLVER_OPT_LEVEL:-0})

group_of() {
    case "$1" in
        src/scheme/*) echo scheme ;;
        src/robot/*) echo robot ;;
        src/qp/*) echo qp ;;
        src/solver/*) echo solver ;;
        *) echo "mutants.sh: $1 is outside the scope (src/scheme, src/robot, src/qp, src/solver)" >&2
           exit 2 ;;
    esac
}

opts=()
declare -A picked=()
for a in "$@"; do
    case "$a" in
        -*) opts+=("$a") ;;
        *) g=$(group_of "$a"); picked[$g]+="$a " ;;
    esac
done
if [ ${#picked[@]} -eq 0 ]; then
    for g in "${groups[@]}"; do picked[$g]=${files[$g]}; done
fi

for g in "${groups[@]}"; do
    [ -n "${picked[$g]:-}" ] || continue
    args=(--jobs "${MUTANTS_JOBS:-1}" --output "mutants.out/$g")
    for f in ${picked[$g]}; do args+=(--file "$f"); done
    for t in ${tests[$g]}; do
        if [ "$t" = lib ]; then args+=(--cargo-arg=--lib); else args+=(--cargo-arg="--test=$t"); fi
    done
    mkdir -p "mutants.out/$g"
    echo "== $g: ${picked[$g]}" >&2
    CARGO_PROFILE_MUTANTS_OPT_LEVEL=${opt_level[$g]} cargo mutants "${args[@]}" "${opts[@]}" ||
        status=$?
    # cargo-mutants exits 2 when mutants were missed, 3 on timeouts: keep going
    if [ "${status:-0}" -ne 0 ] && [ "${status:-0}" -ne 2 ] && [ "${status:-0}" -ne 3 ]; then
        exit "$status"
    fi
    unset status
done
