#!/usr/bin/env bash
# Regenerates the README's figures and comparison table (docs/) with the commands the
# README shows. Needs a release build; the playback screenshot needs Debian's chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/clearance
out=$(mktemp -d)
$bin run worlds/paper_circle.toml --out "$out/paper" >/dev/null
$bin plot "$out/paper" --format png >/dev/null
$bin compare worlds/paper_circle.toml --engines rapier,kinematic --out "$out/compare" --format png >/dev/null
$bin view "$out/paper" -o "$out/paper/playback.html" >/dev/null
mkdir -p docs/figures
for f in fig5_path fig6_tracking_error fig7_clearance fig8_joint_rates fig9_objective iterations; do
    cp "$out/paper/$f.png" "docs/figures/paper_$f.png"
done
cp "$out/compare/fig7_clearance.png" docs/figures/compare_fig7_clearance.png
cp "$out/compare/fig9_objective.png" docs/figures/compare_fig9_objective.png
cp "$out/compare/comparison.md" docs/paper_comparison.md
if command -v chromium >/dev/null 2>&1; then
    chromium --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
        --disable-background-networking --disable-component-update --disable-sync --no-first-run \
        --user-data-dir="$(mktemp -d)" --window-size=1000,700 --virtual-time-budget=8000 \
        --screenshot=docs/figures/paper_playback.png "file://$out/paper/playback.html#frame=last" 2>/dev/null
fi
echo "figures in docs/figures, table in docs/paper_comparison.md"
