#!/usr/bin/env bash
# libFuzzer runs of the file readers (docs/reliability.md, "Fuzzing").
#   scripts/fuzz.sh [SECONDS] [HARNESS...]   (default: 60 s each; all harnesses)
# Builds build-fuzz (clang, BIGRASP_FUZZ=ON: the project's code with fuzzer-no-link + ASan + UBSan,
# UB is a crash; -O1 -g, assertions on), writes the seed corpora (fuzz_make_seeds: generated meshes,
# robots, reach maps and databases, tests/fuzz/seeds/, ../shared/data read in place), then runs each
# harness for SECONDS on build-fuzz/fuzz-corpus/<harness>/ (kept between runs, grows) and the seeds,
# which include the committed reproducers of tests/data/fuzz_regressions/<harness>/ (so every fixed
# bug is re-run first). Limits: -rss_limit_mb=2048 (also the largest single malloc), -timeout=20 s per input (a
# slower input is a hang), -max_len per harness. Crash / timeout / OOM / leak inputs go to
# build-fuzz/fuzz-artifacts/<harness>/. Prints one summary line per harness; exits 1 if any run
# left an artifact (or failed to start), 0 otherwise. CI smoke run: scripts/fuzz.sh 20.
# Environment: FUZZ_BUILD (default build-fuzz), FUZZ_ARGS (extra libFuzzer flags; for long runs that
# go on after a finding: FUZZ_ARGS="-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1").
# To see why an input is rejected: BIGRASP_FUZZ_VERBOSE=1 build-fuzz/fuzz/fuzz_X FILE.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
secs=${1:-60}
shift || true
case $secs in ''|*[!0-9]*) echo "usage: scripts/fuzz.sh [SECONDS] [HARNESS...]" >&2; exit 2 ;; esac
all=(fuzz_mesh fuzz_robot fuzz_reach_map fuzz_grasp_db)
harnesses=("${@:-${all[@]}}")
build=${FUZZ_BUILD:-build-fuzz}
shared=$(cd "$src/.." && pwd)/shared/data
report() { printf 'fuzz.sh: %s\n' "$*"; }

max_len() {
  case $1 in
    fuzz_mesh|fuzz_reach_map) echo 65536 ;;  # = kMaxLen* in tests/fuzz/make_seeds.cc
    fuzz_robot) echo 196608 ;;  # the PR2 URDF is 129 kB
    fuzz_grasp_db) echo 262144 ;;
    *) echo "fuzz.sh: unknown harness '$1' (known: ${all[*]})" >&2; exit 2 ;;
  esac
}
for h in "${harnesses[@]}"; do max_len "$h" >/dev/null; done

t0=$(date +%s)
cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g" -DBIGRASP_WERROR=ON \
  -DBIGRASP_FUZZ=ON -DBIGRASP_BUILD_TESTS=OFF -DBIGRASP_BUILD_BENCH=OFF -DBIGRASP_MPI=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${harnesses[@]}" fuzz_make_seeds
t1=$(date +%s)
report "build: $((t1 - t0)) s"

rm -rf "$build/fuzz-seeds"
"$build/fuzz/fuzz_make_seeds" "$build/fuzz-seeds" "$shared"
report "seeds: $(( $(date +%s) - t1 )) s"

# Suppressions (third-party code only): tests/sanitizers/*.supp plus the fuzz-only tests/fuzz/lsan.supp.
supp=$src/tests/sanitizers
mkdir -p "$build/fuzz-logs"
cat "$supp/lsan.supp" "$src/tests/fuzz/lsan.supp" 2>/dev/null >"$build/fuzz-logs/lsan.supp" || true
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:print_summary=1:handle_abort=1"
export LSAN_OPTIONS="suppressions=$build/fuzz-logs/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
[ -f "$supp/ubsan.supp" ] && UBSAN_OPTIONS+=":suppressions=$supp/ubsan.supp"

status=0
summary=()
for h in "${harnesses[@]}"; do
  name=${h#fuzz_}
  corpus=$build/fuzz-corpus/$h
  artifacts=$build/fuzz-artifacts/$h
  log=$build/fuzz-logs/$h.log
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  dirs=("$corpus" "$build/fuzz-seeds/$name")
  stamp=$build/fuzz-logs/$h.stamp
  touch "$stamp"
  before=$(find "$corpus" -type f | wc -l)
  ts=$(date +%s)
  rc=0
  # shellcheck disable=SC2086
  "$build/fuzz/$h" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=20 -max_len="$(max_len "$h")" \
    -print_final_stats=1 -artifact_prefix="$artifacts/" ${FUZZ_ARGS:-} "${dirs[@]}" >"$log" 2>&1 || rc=$?
  te=$(date +%s)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  # -fork=N prints no final stats: the last status line "#EXECS: cov: ..." counts them.
  [ -n "$execs" ] || execs=$(sed -n 's/^#\([0-9]*\): cov:.*/\1/p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  after=$(find "$corpus" -type f | wc -l)
  found=$(find "$artifacts" -type f -newer "$stamp" | wc -l)
  line="$h: ${execs:-?} executions in $((te - ts)) s, corpus $after inputs (+$((after - before))), peak rss ${rss:-?} MB, $found artifact(s)"
  if [ "$found" -gt 0 ] || [ "$rc" -ne 0 ]; then
    status=1
    line+=" -> FAILED (exit $rc; log $log"
    [ "$found" -gt 0 ] && line+="; $(find "$artifacts" -type f -newer "$stamp" | head -3 | tr '\n' ' ')"
    line+=")"
    grep -m1 -E "^==[0-9]+==ERROR|runtime error|ERROR: libFuzzer|deadly signal|out-of-memory|Timeout|leak" "$log" \
      | sed 's/^/    /' || true
  fi
  summary+=("$line")
  report "$line"
done
report "summary ($secs s per harness, $(( $(date +%s) - t0 )) s in all):"
for line in "${summary[@]}"; do echo "  $line"; done
exit $status
