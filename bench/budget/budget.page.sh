#!/usr/bin/env bash
# title: The per-object budget: gaps between grasps
# Page generator for docs/bench/budget.md (protocol: scripts/bench.sh). Body: bench/budget/gaps.sh's
# tables for the bundled ARMAR-III (300 grasps) and the YuMi test profile (100 grasps).
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
echo "## ARMAR-III"
echo
map=$(bench_arms_map data/robots/armar3/armar3.json armar3)
bench_run bench/budget/gaps.sh --arms-map "$map" --grasps "$(bench_quick 20 300)"
echo
echo "## YuMi"
echo
map=$(bench_arms_map tests/data/robots/yumi.json yumi)
bench_run bench/budget/gaps.sh --robot tests/data/robots/yumi.json --arms-map "$map" --grasps "$(bench_quick 10 100)"
