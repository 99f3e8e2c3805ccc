#!/usr/bin/env bash
# title: Three robots, the same objects
# Page generator for docs/bench/robots.md (protocol: scripts/bench.sh). Body: bench/robots/robots.sh's
# two tables (rates and funnel). The ARMAR-III arms map is the run's shared default map; PR2 and YuMi
# get theirs built by the script (reach build, defaults).
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
map=$(bench_arms_map data/robots/armar3/armar3.json armar3)
mkdir -p "$WORK_DIR/keep"
cp "$map" "$WORK_DIR/keep/armar3.arms.reach"
if [ "${QUICK:-0}" = 1 ]; then
  # Smaller maps for PR2 and YuMi too (the script builds missing ones with the default 32 M samples).
  for r in pr2 yumi; do
    bench_run "$BIGRASP" robot init "$SHARED_DATA/robots/$r/$r.urdf" -o "$WORK_DIR/keep/$r.json" >&2
    bench_run "$BIGRASP" reach build --robot "$WORK_DIR/keep/$r.json" --chain arms --samples 2000000 \
      -o "$WORK_DIR/keep/$r.arms.reach" >&2
  done
fi
bench_run bench/robots/robots.sh --grasps "$(bench_quick 10 50)" --keep "$WORK_DIR/keep"
