#!/usr/bin/env bash
# title: Benchmark: objects (load + medial axis + grasp candidates)
# Page generator for docs/bench/objects.md (protocol: scripts/bench.sh). Body: bench_objects' table.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
bench_run "$BENCH_BIN/bench_objects" --repeat "$(bench_quick 1 5)"
