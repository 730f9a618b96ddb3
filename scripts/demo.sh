#!/usr/bin/env bash
# The main job: set up, build tvsim, run the default scene (frames, log, plots, summary),
# then write its HTML report and print where it is. Run again, it replaces its own previous
# run of the scene (kept whole until the new one ends: tvsim run --overwrite).
#
#   scripts/demo.sh [SCENE [OUT]] [RUN OPTIONS...]
#
# SCENE defaults to scenes/spacecraft_slosh.xml (seed 000's switching adaptive control on
# the sloshing spacecraft), OUT to runs/<scene name>; options (those starting with -) go to
# `tvsim run`, e.g. --set physics.duration=20. TVSIM_BIN=path/to/tvsim uses that binary and
# skips the set-up and the build.
set -euo pipefail
cd "$(dirname "$0")/.."
positional=()
options=()
for a in "$@"; do
  if [ ${#options[@]} -eq 0 ] && [ "${a#-}" = "$a" ] && [ ${#positional[@]} -lt 2 ]; then
    positional+=("$a")
  else
    options+=("$a")
  fi
done
scene=${positional[0]:-scenes/spacecraft_slosh.xml}
out=${positional[1]:-runs/$(basename "$scene" .xml)}
if [ -n "${TVSIM_BIN:-}" ]; then
  tvsim=$TVSIM_BIN
else
  ./scripts/setup-debian.sh
  cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build build -j"$(nproc 2>/dev/null || echo 2)" --target tvsim
  tvsim=./build/tvsim
fi
"$tvsim" run "$scene" --out "$out" --overwrite "${options[@]}"
echo "outputs in $out: log.csv log_columns.json summary.json manifest.json frames/ plots/"
report=$("$tvsim" report "$out")
echo "report: $report (open it in a browser)"
