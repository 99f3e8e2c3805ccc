#!/usr/bin/env bash
# title: Nine robots, the same objects
# Page generator for docs/bench/robots.md (protocol: scripts/bench.sh). Body: bench/robots/robots.sh's
# tables (setup, yield and re-check, rates, funnel). The ARMAR-III arms map is the run's shared default
# map; the other robots get theirs built by the script (reach build, defaults; --quick: 2 M samples).
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
map=$(bench_arms_map data/robots/armar3/armar3.json armar3)
mkdir -p "$WORK_DIR/keep"
cp "$map" "$WORK_DIR/keep/armar3.arms.reach"
quick_maps=()
[ "${QUICK:-0}" = 1 ] && quick_maps=(--map-samples 2000000)
WRITE_ZOO="$BUILD_DIR/bigrasp_write_zoo" bench_run bench/robots/robots.sh --grasps "$(bench_quick 10 50)" \
  --keep "$WORK_DIR/keep" "${quick_maps[@]}"
