#!/usr/bin/env bash
# title: Hand closing benchmark
# Page generator for docs/bench/hand.md (protocol: scripts/bench.sh). Body: the tables of
# bench/grasp/bench_hand.cc at sample spacing 4 mm (default) and 8 mm, and at 4 mm with the culling
# switched off (--no-cull: ClosingObjectOptions::distance_bound = false).
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
poses=$(bench_quick 20 200)

echo "## Sample spacing 4 mm (default)"
echo
bench_run "$BENCH_BIN/bench_hand" "$poses" 0.004
echo
echo "## Sample spacing 8 mm"
echo
bench_run "$BENCH_BIN/bench_hand" "$poses" 0.008
echo
echo "## Sample spacing 4 mm, culling off (\`--no-cull\`)"
echo
bench_run "$BENCH_BIN/bench_hand" --no-cull "$poses" 0.004
