#!/usr/bin/env bash
# title: Collision benchmarks
# Page generator for docs/bench/collision.md (protocol: scripts/bench.sh). Body: the Google Benchmark
# table of bench/collision/collision_bench.cc.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
min_time=$(bench_quick 0.1 1)
bench_run "$BENCH_BIN/bench_collision" --benchmark_min_time="$min_time" \
  --benchmark_out="$WORK_DIR/collision.json" --benchmark_out_format=json >&2
python3 "$SOURCE_DIR/scripts/bench_gbench_md.py" "$WORK_DIR/collision.json"
