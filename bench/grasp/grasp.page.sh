#!/usr/bin/env bash
# title: Grasp benchmarks
# Page generator for docs/bench/grasp.md (protocol: scripts/bench.sh). Body: the wrench-space timing
# table of bench/grasp/wrench_space_bench.cc (--markdown) and the robustness / accuracy runs of
# bench/grasp/wrench_space_check.cc (bench_wrench_check), all printed by the harnesses.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
min_time=$(bench_quick 0.1 1)
robustness=$(bench_quick 4000 100000)
vs_qhull=$(bench_quick 400 6000)
lattice=$(bench_quick 80 800)

echo "## Wrench space timing (\`bench_wrench_space\`)"
echo
bench_run "$BENCH_BIN/bench_wrench_space" --markdown --benchmark_min_time="$min_time"
echo
echo "## Expanding polytope vs qhull on the unit test's 1010 sets"
echo
bench_run "$BENCH_BIN/bench_wrench_check" --vs-qhull test
echo
echo "## Expanding polytope vs qhull on other sets"
echo
bench_run "$BENCH_BIN/bench_wrench_check" --vs-qhull "$vs_qhull" --seed 2
echo
bench_run "$BENCH_BIN/bench_wrench_check" --lattice "$lattice" --seed 1
echo
echo "## Robustness: fallbacks and QR planes"
echo
bench_run "$BENCH_BIN/bench_wrench_check" --robustness "$robustness" --seed 1
