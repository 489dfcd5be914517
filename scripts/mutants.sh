#!/usr/bin/env bash
# Mutation testing of the math with cargo-mutants (slow: not part of CI).
#
#   scripts/mutants.sh                       # the whole scope of .cargo/mutants.toml
#   scripts/mutants.sh 'src/scheme/**'       # only these files (globs, as --file)
#   scripts/mutants.sh src/qp/problem.rs --list   # options go to cargo mutants as-is
#                                            # (give their values as --opt=value)
#
# The scope, the test targets run for each mutant, the timeouts and the excluded
# mutants are in .cargo/mutants.toml; the results go to mutants.out/ (gitignored) and
# the last ones, with the mutants that survive on purpose, are in docs/mutants.md.
# One mutant at a time unless MUTANTS_JOBS says otherwise; on a shared machine run it
# under `nice`.
set -euo pipefail
cd "$(dirname "$0")/.."
version=27.1.0
if ! cargo mutants --version >/dev/null 2>&1; then
    cargo install cargo-mutants --locked --version "$version"
fi
args=()
for a in "$@"; do
    case "$a" in
        -*) args+=("$a") ;;
        *) args+=(--file "$a") ;;
    esac
done
exec cargo mutants --jobs "${MUTANTS_JOBS:-1}" "${args[@]}"
