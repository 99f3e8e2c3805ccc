#!/usr/bin/env bash
# title: Distance bound grid (DistanceBoundGrid) build and query time
# Page generator for docs/bench/geometry.md (protocol: scripts/bench.sh). Body: bench_distance_bound's
# tables at the defaults on 2 threads and 1 thread, and with the two knobs of docs/distance_bound.md.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
repeat=$(bench_quick 1 7)
echo "## Defaults (h = 2 mm, B = 1 cm, v = 1 cm, Bc = 8 cm), TBB default threads"
echo
bench_run "$BENCH_BIN/bench_distance_bound" --repeat "$repeat"
echo
echo "## Defaults, \`--threads 1\`"
echo
bench_run "$BENCH_BIN/bench_distance_bound" --repeat "$repeat" --threads 1
for knob in "--band 0.006" "--cell 0.003"; do
  echo
  echo "## \`$knob\` (bundled vase and bicycle)"
  echo
  # shellcheck disable=SC2086
  bench_run "$BENCH_BIN/bench_distance_bound" --repeat "$repeat" $knob data/objects/vase.obj data/objects/bicycle.obj
done
