#!/usr/bin/env bash
# title: Reachability map benchmarks
# Page generator for docs/bench/reach.md (protocol: scripts/bench.sh). Body: reach_bench's accuracy,
# speed and lookup tables, and the bundled robot's default maps built by the CLI under GNU time.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
robot=data/robots/armar3/armar3.json
echo "## Accuracy against IK ground truth (arms map, 14 DoF, X_LR)"
echo
bench_run "$BENCH_BIN/reach_bench" accuracy --samples "$(bench_quick 2000000 32000000)" --ik-poses "$(bench_quick 20 200)"
echo
echo "## Build speed"
echo
bench_run "$BENCH_BIN/reach_bench" speed --samples "$(bench_quick 500000 32000000)"
echo
echo "## Default maps of the bundled robot (CLI)"
echo
echo "| map | command | wall s | CPU user s | peak RSS MiB | reached cells | file MiB |"
echo "|---|---|---|---|---|---|---|"
for chain in base arms; do
  samples=()
  [ "${QUICK:-0}" = 1 ] && samples=(--samples 1000000)
  map=$WORK_DIR/armar3_$chain.reach
  bench_run /usr/bin/time -f '%e %U %M' -o "$WORK_DIR/$chain.time" \
    "$BIGRASP" reach build --robot "$robot" --chain "$chain" "${samples[@]}" -o "$map" >&2
  read -r wall user rss < "$WORK_DIR/$chain.time"
  "$BIGRASP" reach info "$map" > "$WORK_DIR/$chain.info"
  cells=$(sed -n 's/^reached cells: \([0-9]*\) of.*/\1/p' "$WORK_DIR/$chain.info")
  echo "| $chain | \`bigrasp reach build --robot $robot --chain $chain${samples[*]:+ ${samples[*]}} -o armar3_$chain.reach\` | $wall | $user | $((rss / 1024)) | $cells | $(awk -v b="$(stat -c %s "$map")" 'BEGIN { printf "%.1f", b / 1048576 }') |"
done
# The arms map as the pages after this one would build it: reuse it (same binary, same command).
if [ "${QUICK:-0}" = 0 ] && [ -n "${BENCH_CACHE:-}" ] && [ ! -s "$BENCH_CACHE/armar3.arms.reach" ]; then
  cp "$WORK_DIR/armar3_arms.reach" "$BENCH_CACHE/armar3.arms.reach"
  grep "chain arms" "$BENCH_CMD_LOG" | tail -n 1 > "$BENCH_CACHE/armar3.arms.reach.cmd"
fi
echo
bench_run /usr/bin/time -f '%e %U %M' -o "$WORK_DIR/load.time" "$BIGRASP" reach info "$WORK_DIR/armar3_arms.reach" > "$WORK_DIR/load.info"
read -r wall user rss < "$WORK_DIR/load.time"
echo "Loading the arms map (\`bigrasp reach info\`, which loads the whole map): $wall s wall, $user s user, peak RSS $((rss / 1024)) MiB; the map's own estimate: $(sed -n 's/^memory when loaded: //p' "$WORK_DIR/load.info")."
echo
echo "## Lookup time"
echo
bench_run "$BENCH_BIN/reach_bench" lookup --map "$WORK_DIR/armar3_arms.reach"
