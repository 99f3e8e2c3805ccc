#!/usr/bin/env bash
# title: Kinematics benchmarks
# Page generator for docs/bench/kinematics.md (protocol: scripts/bench.sh). Body: bench_ik's tables
# (ARMAR-III at two tolerances, PR2, YuMi) and the FK / Jacobian Google Benchmark table.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
n=$(bench_quick 200 2000)
echo "## IK (\`bench/kinematics/ik_bench.cc\`)"
echo
echo "### ARMAR-III, tolerance 0.1 mm / 1 mrad (the project default)"
echo
bench_run "$BENCH_BIN/bench_ik" "$n"
echo
echo "### ARMAR-III, tolerance 1e-5 m / 1e-5 rad"
echo
bench_run "$BENCH_BIN/bench_ik" "$n" data/robots/armar3/armar3.json 1e-5
for r in pr2 yumi; do
  echo
  echo "### $r (test profile \`tests/data/robots/$r.json\`), tolerance 0.1 mm / 1 mrad"
  echo
  bench_run "$BENCH_BIN/bench_ik" "$n" "tests/data/robots/$r.json"
done
echo
echo "## FK and Jacobian (\`bench/kinematics/fk_jacobian_bench.cc\`)"
echo
bench_run "$BENCH_BIN/bench_kinematics" --benchmark_min_time="$(bench_quick 0.1 0.5)" \
  --benchmark_out="$WORK_DIR/fk.json" --benchmark_out_format=json >&2
python3 "$SOURCE_DIR/scripts/bench_gbench_md.py" "$WORK_DIR/fk.json"
