#!/usr/bin/env bash
# title: plan --rest: grasps the robot reaches with the object on a table
# Page generator for docs/bench/rest.md (protocol: scripts/bench.sh). Body: bench/rest/rest.sh's table.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
map=$(bench_arms_map data/robots/armar3/armar3.json armar3)
[ "${QUICK:-0}" = 1 ] && echo "(quick mode: the same harness; only the arms map is smaller)" && echo
bench_run env ARMS_MAP="$map" bench/rest/rest.sh "$BUILD_DIR"
