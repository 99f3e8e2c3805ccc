#!/usr/bin/env bash
# Builds a ThreadSanitizer-instrumented oneTBB for scripts/sanitize.sh tsan and prints its CMake
# package folder (TBB_DIR) as the last line of stdout (everything else goes to stderr).
#   scripts/tsan_tbb.sh          (JOBS: parallel build jobs, default nproc)
# Why: Debian's libtbb12 is not instrumented, so TSan cannot see TBB's task hand-off (the
# acquire/release inside the scheduler) and reports TBB's partitioner and parallel_sort code, and
# any data a task was handed, as races. This is the same upstream source Debian 12 ships
# (onetbb 2021.8.0, libtbb.so.12, same ABI), built with -DTBB_SANITIZE=thread; the TSan test
# executables load it through their RUNPATH instead of /lib/x86_64-linux-gnu/libtbb.so.12, and
# Embree (which needs libtbb.so.12 too) then shares that one copy.
# Debian's patches (onetbb_2021.8.0-2+deb12u1.debian.tar.xz) are NOT applied: on amd64 with
# TBB_TEST=OFF and TBB_STRICT=OFF none of them changes what is compiled. Five touch only the test
# suite (remove-unaligned-test, test-less-stress, single-cpu, skip-test-mutex) or the -Werror set
# (warning-flags); fetchadd4 and 776.diff add ITT arch ids for s390x/hppa/others; the mips one
# enables tbbmalloc on mips.
# Where (all git-ignored, /build*/): build-tsan-tbb/cache (the tarball), src, build, install.
# Idempotent: an install whose stamp names the same version, tarball sha256 and flags is reused.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)/build-tsan-tbb
version=2021.8.0
tarball=onetbb_${version}.orig.tar.xz
url=http://deb.debian.org/debian/pool/main/o/onetbb/$tarball
sha256=7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef
jobs=${JOBS:-$(nproc)}
prefix=$root/install
tbb_dir=$prefix/lib/cmake/TBB
flags=(-DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
       "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g -DNDEBUG"
       -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_STRICT=OFF -DTBB_EXAMPLES=OFF
       -DTBB_DISABLE_HWLOC_AUTOMATIC_SEARCH=ON -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib)
stamp_file=$prefix/.bigrasp-tsan-tbb
want_stamp="oneTBB $version sha256=$sha256 $(gcc -dumpfullversion) ${flags[*]}"
log() { printf 'tsan_tbb.sh: %s\n' "$*" >&2; }

mkdir -p "$root/cache"
exec 9>"$root/.lock"
flock 9   # two sanitize runs at once build it once

if [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$want_stamp" ] && [ -f "$tbb_dir/TBBConfig.cmake" ]; then
  log "instrumented oneTBB $version already installed in $prefix"
  echo "$tbb_dir"
  exit 0
fi

t0=$(date +%s)
archive=$root/cache/$tarball
if [ -f "$archive" ] && ! echo "$sha256  $archive" | sha256sum --quiet -c - >/dev/null 2>&1; then
  log "cached $tarball has the wrong sha256; downloading it again"
  rm -f "$archive"
fi
if [ ! -f "$archive" ]; then
  log "downloading $url"
  curl -fsSL --retry 3 -o "$archive.part" "$url"
  if ! echo "$sha256  $archive.part" | sha256sum --quiet -c -; then
    log "sha256 mismatch for $url (want $sha256, got $(sha256sum "$archive.part" | cut -d' ' -f1))"
    rm -f "$archive.part"
    exit 1
  fi
  mv "$archive.part" "$archive"
fi
echo "$sha256  $archive" | sha256sum --quiet -c -

rm -rf "$root/src" "$root/build" "$prefix"
mkdir -p "$root/src"
tar -xJf "$archive" -C "$root/src"
srcdir=$root/src/oneTBB-$version
[ -f "$srcdir/CMakeLists.txt" ] || { log "no $srcdir/CMakeLists.txt in $tarball"; exit 1; }

log "configuring (log: $root/configure.log)"
cmake -S "$srcdir" -B "$root/build" "${flags[@]}" >"$root/configure.log" 2>&1 || { cat "$root/configure.log" >&2; exit 1; }
log "building with -j$jobs"
cmake --build "$root/build" -j"$jobs" >&2
cmake --install "$root/build" >"$root/install.log" 2>&1 || { cat "$root/install.log" >&2; exit 1; }
[ -f "$tbb_dir/TBBConfig.cmake" ] || { log "no $tbb_dir/TBBConfig.cmake after install"; exit 1; }
# Instrumented? The TSan runtime's entry points must be imported by the library.
nm -D "$prefix/lib/libtbb.so.12" | grep -q ' U __tsan_' || { log "$prefix/lib/libtbb.so.12 is not TSan-instrumented"; exit 1; }
echo "$want_stamp" >"$stamp_file"
log "built and installed oneTBB $version (TSan) in $(( $(date +%s) - t0 )) s"
echo "$tbb_dir"
