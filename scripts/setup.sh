#!/usr/bin/env bash
# Installs the Debian 12 packages bigrasp needs, only those that are missing.
# Usage: scripts/setup.sh   (as root, or with sudo available)
set -euo pipefail
PKGS=(
  build-essential cmake pkg-config git
  libeigen3-dev        # core math
  libembree-dev        # ray queries: hand closing, renderer, inside tests
  libfcl-dev           # collision checks
  libassimp-dev        # mesh loading
  liburdfdom-dev       # URDF parsing
  libtinyxml-dev       # SRDF (robot init); also a dependency of liburdfdom-dev
  libcgal-dev          # 3D Delaunay for the medial axis
  libsuitesparse-dev   # CHOLMOD (see README dependency table)
  libtbb-dev           # thread pool
  libqhull-dev         # 6D convex hull (reentrant libqhull_r)
  libsqlite3-dev sqlite3
  libcli11-dev         # command line
  nlohmann-json3-dev   # profiles, params
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libpng-dev           # PNG writer
  libzstd-dev          # reachability map payload compression
  libssl-dev           # SHA-256 of profiles, meshes (provenance)
  libopenmpi-dev openmpi-bin  # plan --mpi (pipeline/mpi_driver.h) and its tests
  libmujoco-dev        # bigrasp validate: the MuJoCo 2.2 physics check (src/physics/)
  libbullet-extras-dev # HACD convex decomposition of objects for that check (physics/convex_pieces.h)
  ccache
  chromium             # screenshot test of db report (tests/tools/db_report_test.cc)
  python3 time         # scripts/bench.sh page generators (Google Benchmark JSON -> markdown, GNU time)
  python3-matplotlib   # the physics page's plot (bench/physics/physics.page.sh); docs/python.md's example
  pybind11-dev python3-dev  # the Python module (python/, BIGRASP_PYTHON)
  python3-numpy python3-pytest  # its arrays and its tests (tests/python/)
  libhdf5-dev          # db export --format acronym (src/interop/acronym_h5.cc)
  libyaml-cpp-dev      # db export --format moveit (src/interop/moveit_yaml.cc)
  libjs-three          # three.js for db report --html's 3D view (copied into the build, src/interop/CMakeLists.txt)
  python3-h5py python3-yaml  # the export tests read the files back with the tools users read them with
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer harnesses (tests/fuzz/), clang's ASan/UBSan runtime
  curl xz-utils        # scripts/tsan_tbb.sh: fetches and unpacks Debian's oneTBB source for the TSan build
)
# Node.js and npm for the browser and glTF tests (tests/web/: playwright-core, gltf-validator from the
# npm registry, installed by scripts/test.sh). Debian's packages unless a node with npm is present
# (NodeSource's nodejs ships npm and conflicts with Debian's npm package).
command -v npm >/dev/null 2>&1 || PKGS+=(nodejs npm)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
