#!/usr/bin/env bash
# Sanitizer builds and their test runs (docs/reliability.md, "Sanitizers").
#   scripts/sanitize.sh [asan|asan-ci|tsan|all]      (default: all)
# asan: build-asan (gcc, ASan+UBSan, -O1 -g, warnings as errors, no benchmarks: no test needs one)
#       and the WHOLE ctest suite. Any ASan report, leak (LSan) or UBSan finding fails its test.
# asan-ci: the same build and suite without the tests listed in tests/sanitizers/asan_ci_skip.txt
#       (1 s or more in Release: 16-150x that under ASan; what .ci/run runs within its budget).
# tsan: build-tsan (gcc, TSan, -O1 -g) and the tests labelled `threaded` (tests/CMakeLists.txt:
#       bigrasp_add_test(... THREADED <gtest filter>)): planner thread pool, reach map sampling,
#       render, grasp writer, library pipeline.
#       TBB: Debian's libtbb is not instrumented (TSan cannot see its task hand-off and reports TBB's
#       own partitioner and parallel_sort code, and the data a task was handed, as races), so tsan
#       builds oneTBB 2021.8.0 (Debian 12's source) with -DTBB_SANITIZE=thread by scripts/tsan_tbb.sh
#       into build-tsan-tbb/install (once; reused after), configures build-tsan with its TBB_DIR, and
#       checks with ldd that every threaded test executable loads that libtbb.so.12 (through the
#       RUNPATH CMake gives it; Embree then shares the same copy), not /lib/x86_64-linux-gnu's.
# Suppressions (third-party code only, one reason per line): tests/sanitizers/{lsan,tsan,ubsan}.supp.
# Tests that cannot run under a sanitizer skip with a message; they read BIGRASP_SANITIZER (set here)
# or the compiler's __SANITIZE_ADDRESS__ / __SANITIZE_THREAD__ (tests/sanitizer.h).
# Environment: JOBS (default: nproc), CTEST_ARGS (extra ctest arguments, e.g. "-R GraspDb"),
# TSAN_TBB_DIR: use this CMake package folder (lib/cmake/TBB) of a oneTBB built with
# -DTBB_SANITIZE=thread instead of building one with scripts/tsan_tbb.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
mode=${1:-all}
jobs=${JOBS:-$(nproc)}
supp=$src/tests/sanitizers
case $mode in asan|asan-ci|tsan|all) ;; *) echo "usage: scripts/sanitize.sh [asan|asan-ci|tsan|all]" >&2; exit 2 ;; esac

# -O1 -g: fast enough to run the suite, symbolised stacks; NDEBUG as in the Release build CI tests.
common=(-DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
        "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g -DNDEBUG"
        -DBIGRASP_WERROR=ON -DBIGRASP_BUILD_BENCH=OFF)

stamp() { date +%s; }
report() { printf 'sanitize.sh: %s\n' "$*"; }

run_asan() {
  local t0 t1 t2
  t0=$(stamp)
  cmake -S . -B build-asan "${common[@]}" -DBIGRASP_SANITIZE=ON -DBIGRASP_TSAN=OFF >/dev/null
  cmake --build build-asan -j"$jobs"
  t1=$(stamp)
  report "asan build: $((t1 - t0)) s"
  export BIGRASP_SANITIZER=address
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:print_summary=1"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp"
  local exclude=()
  if [ "${1:-}" = ci ]; then
    # ^(A|B|...)$ of the listed names, dots escaped.
    local names
    names=$(grep -v '^#' "$supp/asan_ci_skip.txt" | awk 'NF {gsub(/\./, "\\."); print $1}' | paste -sd'|')
    exclude=(-E "^($names)\$")
    report "asan-ci: leaving out the $(grep -vc '^#' "$supp/asan_ci_skip.txt") tests of tests/sanitizers/asan_ci_skip.txt"
  fi
  # shellcheck disable=SC2086
  (cd build-asan && ctest --output-on-failure -j"$jobs" "${exclude[@]}" ${CTEST_ARGS:-})
  t2=$(stamp)
  report "asan ctest: $((t2 - t1)) s"
}

run_tsan() {
  local t0 t1 t2
  t0=$(stamp)
  local tbb_dir=${TSAN_TBB_DIR:-}
  [ -n "$tbb_dir" ] || tbb_dir=$(JOBS=$jobs scripts/tsan_tbb.sh | tail -n 1)
  tbb_dir=$(cd "$tbb_dir" && pwd)
  [ -f "$tbb_dir/TBBConfig.cmake" ] || { report "no TBBConfig.cmake in $tbb_dir"; exit 1; }
  t1=$(stamp)
  report "instrumented TBB: $tbb_dir ($((t1 - t0)) s)"
  # -DTBB_DIR overrides a cached one (e.g. Debian's /usr/lib/x86_64-linux-gnu/cmake/TBB from an
  # older build-tsan); find_package(TBB), also Embree's, then loads this package and the objects
  # that include TBB's headers are rebuilt.
  cmake -S . -B build-tsan "${common[@]}" -DTBB_DIR:PATH="$tbb_dir" -DBIGRASP_TSAN=ON -DBIGRASP_SANITIZE=OFF >/dev/null
  local cached
  cached=$(sed -n 's/^TBB_DIR:[A-Z]*=//p' build-tsan/CMakeCache.txt)
  [ "$cached" = "$tbb_dir" ] || { report "build-tsan found TBB in '$cached', not $tbb_dir"; exit 1; }
  # Only the test executables that hold threaded tests, and the CLI some of them run
  # (tests/CMakeLists.txt: bigrasp_add_test(... THREADED filter) adds them to bigrasp_threaded_tests).
  cmake --build build-tsan -j"$jobs" --target bigrasp_threaded_tests
  t2=$(stamp)
  report "tsan build: $((t2 - t1)) s"
  # The instrumented libtbb.so.12 must be the one loaded at run time: ldd every executable the
  # threaded tests run (and the CLI), through its RUNPATH. One that loads no libtbb (test_db: its
  # writer thread is a std::thread) passes.
  local tbb_lib exes exe got n_tbb=0
  tbb_lib=$(cd "$tbb_dir/../.." && pwd)/libtbb.so.12   # <prefix>/lib/cmake/TBB -> <prefix>/lib
  exes=$(cd build-tsan && ctest -L threaded --show-only=json-v1 |
         python3 -c 'import json,sys; print("\n".join(sorted({t["command"][0] for t in json.load(sys.stdin)["tests"] if t.get("command")})))')
  [ -n "$exes" ] || { report "ctest -L threaded lists no test"; exit 1; }
  [ ! -x build-tsan/bigrasp ] || exes+=$'\n'$(pwd)/build-tsan/bigrasp
  while read -r exe; do
    got=$(ldd "$exe" | awk '$1 ~ /^libtbb\.so/ {print $3}')
    [ -n "$got" ] || continue
    [ "$(readlink -f "$got")" = "$(readlink -f "$tbb_lib")" ] ||
      { report "$exe loads libtbb from '$got', not $tbb_lib"; exit 1; }
    n_tbb=$((n_tbb + 1))
  done <<<"$exes"
  report "$n_tbb of the $(wc -l <<<"$exes") threaded test executables (and CLI) load libtbb: all $tbb_lib"
  export BIGRASP_SANITIZER=thread
  export TSAN_OPTIONS="halt_on_error=1:abort_on_error=1:second_deadlock_stack=1:history_size=4:suppressions=$supp/tsan.supp"
  (cd build-tsan && ctest --output-on-failure -j"$jobs" -L threaded ${CTEST_ARGS:-})
  local t3
  t3=$(stamp)
  report "tsan ctest -L threaded: $((t3 - t2)) s"
}

case $mode in
  asan) run_asan ;;
  asan-ci) run_asan ci ;;
  tsan) run_tsan ;;
  all) run_asan; run_tsan ;;
esac
