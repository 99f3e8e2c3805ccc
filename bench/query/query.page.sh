#!/usr/bin/env bash
# title: Online query benchmarks
# Page generator for docs/bench/query.md (protocol: scripts/bench.sh). Plans 30 real vase grasps and
# a base map, then query_bench on a replicated database of 4 x 10000 grasps, one of 200 x 5000
# (1 M grasps) and one of 2000 x 5000 (10 M grasps, ~10 GB; both skipped with QUICK=1).
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
robot=data/robots/armar3/armar3.json
bench_run "$BIGRASP" plan --robot "$robot" --object data/objects/vase.obj --grasps 30 \
  --db "$WORK_DIR/qq.db" --threads 1 --map-samples 5000000 --quiet >&2
bench_run "$BIGRASP" reach build --robot "$robot" --chain base --samples 2000000 \
  -o "$WORK_DIR/qbase.reach" --threads 1 >&2
echo "## 4 objects x 10000 grasps"
echo
if [ "${QUICK:-0}" = 1 ]; then
  bench_run "$BENCH_BIN/query_bench" "$WORK_DIR/qq.db" vase "$WORK_DIR/qbase.reach" "$robot" "$WORK_DIR/qbig.db" 1000 2 3
else
  bench_run "$BENCH_BIN/query_bench" "$WORK_DIR/qq.db" vase "$WORK_DIR/qbase.reach" "$robot" "$WORK_DIR/qbig.db" 10000 4 20
fi
rm -f "$WORK_DIR"/qbig.db*
echo
echo "## One million grasps (200 objects x 5000 grasps)"
echo
if [ "${QUICK:-0}" = 1 ]; then
  echo "(skipped in quick mode)"
else
  bench_run "$BENCH_BIN/query_bench" "$WORK_DIR/qq.db" vase "$WORK_DIR/qbase.reach" "$robot" "$WORK_DIR/million.db" 5000 200 20 verify
  echo
  echo "Database file: $(awk -v b="$(stat -c %s "$WORK_DIR/million.db")" 'BEGIN { printf "%.2f GB, %.2f KB per grasp (with its contacts, indexes and R*Tree)", b / 1e9, b / 1e3 / (200 * 5000) }')."
  rm -f "$WORK_DIR"/million.db*
fi
echo
echo "## Ten million grasps (2000 objects x 5000 grasps)"
echo
# The scale benchmark (issue 16): ~10 GB at ~1 KB per grasp; needs that much free disk in WORK_DIR.
if [ "${QUICK:-0}" = 1 ]; then
  echo "(skipped in quick mode)"
else
  bench_run "$BENCH_BIN/query_bench" "$WORK_DIR/qq.db" vase "$WORK_DIR/qbase.reach" "$robot" "$WORK_DIR/ten_million.db" 5000 2000 20 verify
  rm -f "$WORK_DIR"/ten_million.db*
fi
