# shellcheck shell=bash
# Helpers for page generators (bench/<dir>/<page>.page.sh); sourced, not run:
#   . "$SOURCE_DIR/scripts/bench_lib.sh"
# The protocol itself is described in scripts/bench.sh.

# bench_run CMD [ARGS...]: runs a harness command with stdout and stderr passed through, and appends
# the command (paths shown relative to SOURCE_DIR / BUILD_DIR / SHARED_DATA / WORK_DIR) and its wall
# time to BENCH_CMD_LOG, from which scripts/bench.sh writes the page header's command list. Returns
# the command's exit status.
bench_run() {
  local t0 t1 rc=0 shown
  shown=$(bench_show_cmd "$@")
  t0=$(date +%s.%N)
  "$@" || rc=$?
  t1=$(date +%s.%N)
  if [ -n "${BENCH_CMD_LOG:-}" ]; then
    printf '%s\t%s\t%s\n' "$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')" "$rc" "$shown" >> "$BENCH_CMD_LOG"
  fi
  return $rc
}

# bench_show_cmd CMD [ARGS...]: the command as one shell-quoted line with the env paths abbreviated.
bench_show_cmd() {
  local out="" a q
  for a in "$@"; do
    q=$(printf '%q' "$a")
    [ -n "${WORK_DIR:-}" ] && q=${q//$WORK_DIR/\$WORK_DIR}
    [ -n "${BUILD_DIR:-}" ] && q=${q//$BUILD_DIR/\$BUILD_DIR}
    [ -n "${SHARED_DATA:-}" ] && q=${q//$SHARED_DATA/\$SHARED_DATA}
    [ -n "${SOURCE_DIR:-}" ] && q=${q//$SOURCE_DIR\//}
    out+="${out:+ }$q"
  done
  printf '%s' "$out"
}

# bench_quick QUICK_VALUE FULL_VALUE: prints the first when QUICK=1 (scripts/bench.sh --quick), else
# the second. The full values are the page's documented parameters.
bench_quick() { if [ "${QUICK:-0}" = 1 ]; then printf '%s' "$1"; else printf '%s' "$2"; fi; }

# bench_arms_map PROFILE NAME: prints the path of the robot's default arms reachability map (as
# `bigrasp reach build --robot PROFILE --chain arms` builds it: 32 M samples), built once per bench.sh
# run into BENCH_CACHE/NAME.arms.reach by this run's binary and shared by the pages that need it.
# With QUICK=1: 2 M samples (the quick header says the parameters are not the page's). The cache
# (BENCH_CACHE) is emptied at the start of every bench.sh run.
bench_arms_map() {
  local profile=$1 name=$2 map samples=()
  map=${BENCH_CACHE:?BENCH_CACHE unset: run from scripts/bench.sh}/$name.arms.reach
  [ "${QUICK:-0}" = 1 ] && samples=(--samples 2000000)
  if [ ! -s "$map" ]; then
    mkdir -p "$BENCH_CACHE"
    bench_run "$BIGRASP" reach build --robot "$profile" --chain arms "${samples[@]}" -o "$map" >&2 ||
      { rm -f "$map"; return 1; }
    [ -z "${BENCH_CMD_LOG:-}" ] || tail -n 1 "$BENCH_CMD_LOG" > "$map.cmd"
  elif [ -n "${BENCH_CMD_LOG:-}" ]; then
    # Built earlier in this bench.sh run (same binary): list the command, marked as reused.
    awk -F'\t' -v OFS='\t' '{ $1 = "reused, built in " $1 " s by an earlier page"; print }' "$map.cmd" >> "$BENCH_CMD_LOG" 2>/dev/null || true
  fi
  printf '%s' "$map"
}
