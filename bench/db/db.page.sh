#!/usr/bin/env bash
# title: Grasp database benchmarks
# Page generator for docs/bench/db.md (protocol: scripts/bench.sh). Body: the Google Benchmark table
# of bench/db/db_bench.cc, plus the SQLite version it ran with.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
mkdir -p "$WORK_DIR/scratch"
bench_run env BIGRASP_BENCH_DIR="$WORK_DIR/scratch" "$BENCH_BIN/bench_db" --benchmark_min_time="$(bench_quick 0.05 1)" \
  --benchmark_out="$WORK_DIR/db.json" --benchmark_out_format=json >&2
python3 "$SOURCE_DIR/scripts/bench_gbench_md.py" "$WORK_DIR/db.json"
echo
echo "SQLite: the system libsqlite3, package libsqlite3-0 $(dpkg-query -W -f='${Version}' libsqlite3-0 2>/dev/null || echo '(version unknown)')."
