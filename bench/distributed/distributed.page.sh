#!/usr/bin/env bash
# title: One library, three ways: one process, MPI, shards
# Page generator for docs/bench/distributed.md (protocol: scripts/bench.sh). Runs
# bench/distributed/distributed.sh into WORK_DIR (it fails unless all four databases have the same
# digest) and prints its tables (OUT/results.txt) and the load it recorded before each configuration.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
out=$WORK_DIR/dist
mkdir -p "$out"
cp "$(bench_arms_map data/robots/armar3/armar3.json armar3)" "$out/armar3_arms.reach"
if [ "${QUICK:-0}" = 1 ]; then
  bench_run bench/distributed/distributed.sh --out "$out" --limit 6 --long 0 --max-wait 0 >&2
else
  bench_run bench/distributed/distributed.sh --out "$out" >&2
fi
echo "## Results"
echo
echo "All four databases (a)-(d) have the same \`db digest\` (the script fails otherwise):"
echo
echo '```'
grep -m1 '^library: ' "$out/results.txt"
echo '```'
echo
echo "Load (1-minute average) as the script recorded it:"
echo
grep -E '^(waited |== |load at )' "$out/distributed.log" | sed 's/^/- /; s/: .*--db /: ... --db /'
echo
sed '1,2d' "$out/results.txt"
