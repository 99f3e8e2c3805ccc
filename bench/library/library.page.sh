#!/usr/bin/env bash
# title: A library at scale: 1000 objects x 100 grasps, one process and two shards (issue 31, items 4 and 5)
# Page generator for docs/bench/library.md (protocol: scripts/bench.sh). Runs bench/library/library.sh
# into WORK_DIR (it fails unless the sharded and merged database has the one-process database's
# digest) and prints the load it recorded and its tables (OUT/results.txt).
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
out=$WORK_DIR/library
mkdir -p "$out"
map=$(bench_arms_map data/robots/armar3/armar3.json armar3)
if [ "${QUICK:-0}" = 1 ]; then
  bench_run bench/library/library.sh --out "$out" --objects 40 --grasps 10 --arms-map "$map" --max-wait 0 >&2
else
  bench_run bench/library/library.sh --out "$out" --arms-map "$map" >&2
fi
echo "## Load and runs"
echo
grep -E '^(date|machine|library|waited |== |time |load at |digest )' "$out/library.log" |
  sed 's/^/- /; s|'"$out"'|OUT|g; s|'"$SOURCE_DIR"'/||g; s|--arms-map [^ ]*|--arms-map MAP|g'
echo
cat "$out/results.txt"
rm -f "$out"/*.db "$out"/*.db-wal "$out"/*.db-shm
