#!/usr/bin/env bash
# The main job: set up, build tvsim, run the default scene (frames, log, plots, summary),
# then write its HTML report and print where it is. Run again, it replaces its own previous
# run of the scene (kept whole until the new one ends: tvsim run --overwrite).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup-debian.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc 2>/dev/null || echo 2)" --target tvsim
scene=${1:-scenes/spacecraft_slosh.xml}
out=${2:-runs/$(basename "$scene" .xml)}
./build/tvsim run "$scene" --out "$out" --overwrite
echo "outputs in $out: log.csv log_columns.json summary.json manifest.json frames/ plots/"
report=$(./build/tvsim report "$out")
echo "report: $report (open it in a browser)"
