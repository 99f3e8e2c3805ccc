cmake_minimum_required(VERSION 3.20)
project(bigrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BIGRASP_WERROR "Treat warnings as errors" OFF)
option(BIGRASP_SANITIZE "Build with ASan+UBSan" OFF)
option(BIGRASP_TSAN "Build with ThreadSanitizer" OFF)
option(BIGRASP_BUILD_TESTS "Build tests" ON)
option(BIGRASP_BUILD_BENCH "Build benchmarks" ON)
option(BIGRASP_MPI "Build 'plan --mpi' (Open MPI: libopenmpi-dev)" ON)
# bigrasp validate / plan --validate (MuJoCo 2.2: libmujoco-dev; HACD: libbullet-extras-dev). Default:
# on when both are installed (scripts/setup.sh installs them); a build without says so on 'validate'.
find_package(mujoco QUIET)
find_path(BULLET_HACD_INCLUDE_DIR HACD/hacdHACD.h PATH_SUFFIXES bullet)
find_library(BULLET_HACD_LIBRARY HACD)
if(mujoco_FOUND AND BULLET_HACD_INCLUDE_DIR AND BULLET_HACD_LIBRARY)
  set(BIGRASP_MUJOCO_DEFAULT ON)
else()
  set(BIGRASP_MUJOCO_DEFAULT OFF)
endif()
option(BIGRASP_MUJOCO "Build 'bigrasp validate' (MuJoCo physics check: libmujoco-dev, libbullet-extras-dev)"
       ${BIGRASP_MUJOCO_DEFAULT})
# The Python module (python/, docs/python.md; pybind11-dev, python3-dev, python3-numpy). Default: on
# when pybind11 is installed (scripts/setup.sh installs it) and the build is not instrumented (an
# ASan/TSan/fuzz extension would need the sanitizer runtime preloaded into python3).
# The interpreter: Debian's /usr/bin/python3 when present (its headers come with python3-dev and its
# numpy with python3-numpy), not whatever python3 is first on PATH (a pyenv or venv interpreter
# without numpy); -DPython_EXECUTABLE=... chooses another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the bigrasp module and its tests")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(pybind11_FOUND AND NOT BIGRASP_SANITIZE AND NOT BIGRASP_TSAN AND NOT BIGRASP_FUZZ)
  set(BIGRASP_PYTHON_DEFAULT ON)
else()
  set(BIGRASP_PYTHON_DEFAULT OFF)
endif()
option(BIGRASP_PYTHON "Build the Python module (pybind11-dev, python3-dev; build/python/bigrasp)" ${BIGRASP_PYTHON_DEFAULT})
option(BIGRASP_FUZZ "libFuzzer harnesses (tests/fuzz/, clang only): project code with fuzzer-no-link+ASan+UBSan" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # Paths relative to the source tree in the cache keys (CCACHE_BASEDIR), and the working directory
  # not hashed for -g builds (sanitizer and fuzz builds): two clones at different paths share hits.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
                                  CCACHE_NOHASHDIR=1 ${CCACHE_PROGRAM})
endif()

# Warnings for the project's own code only (third-party headers are SYSTEM).
add_library(bigrasp_warnings INTERFACE)
target_compile_options(bigrasp_warnings INTERFACE -Wall -Wextra -Wshadow -Wno-unused-parameter)
if(BIGRASP_WERROR)
  target_compile_options(bigrasp_warnings INTERFACE -Werror)
endif()
if(BIGRASP_SANITIZE)
  # UBSan findings are fatal (no recovery), so a ctest fails on the first one (scripts/sanitize.sh).
  # float-cast-overflow (a double outside the target integer's range, e.g. a grid index) is UB that
  # gcc's -fsanitize=undefined leaves out.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
endif()
if(BIGRASP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(BIGRASP_FUZZ)
  # Every target of the project gets coverage instrumentation + ASan + UBSan (UB is a crash, not a
  # message); only the harnesses (tests/fuzz/CMakeLists.txt) link libFuzzer's main with -fsanitize=fuzzer.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BIGRASP_FUZZ=ON needs clang (libFuzzer), but CMAKE_CXX_COMPILER is "
                        "${CMAKE_CXX_COMPILER_ID} '${CMAKE_CXX_COMPILER}': configure a fresh build folder with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does)")
  endif()
  if(BIGRASP_SANITIZE OR BIGRASP_TSAN)
    message(FATAL_ERROR "BIGRASP_FUZZ=ON already builds with ASan+UBSan; turn BIGRASP_SANITIZE and BIGRASP_TSAN off")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- third-party packages (Debian 12) -------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(embree 3 REQUIRED)
pkg_check_modules(FCL REQUIRED IMPORTED_TARGET fcl)
find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)
pkg_check_modules(QHULL_R REQUIRED IMPORTED_TARGET qhull_r)
find_package(SQLite3 REQUIRED)
find_package(PNG REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
if(BIGRASP_MPI)
  find_package(MPI COMPONENTS C)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "BIGRASP_MPI=ON but no MPI found: install libopenmpi-dev (scripts/setup.sh) or "
                        "configure with -DBIGRASP_MPI=OFF (then 'plan --mpi' says so; shards still work)")
  endif()
endif()

# Version / provenance: the git SHA is taken at build time (src/core/CMakeLists.txt, cmake/git_sha.cmake).

# ---- layers: each folder defines one library; edges are stated in each folder ---------------
# The allowed edges are the table in tests/layers/check_layers.cmake (a ctest checks includes and
# links against it): core <- kinematics, geometry, kernels, db; geometry <- raycast, render, medial;
# collision (geometry, kinematics) <- robot_setup; reach (kinematics, kernels); grasp (raycast,
# collision, medial); planner (grasp, reach); query, pipeline (planner, db); tools (all).
set(BIGRASP_LAYERS core kinematics geometry raycast collision robot_setup medial render grasp reach planner query)
# (db/ needs only core; it is added after the src/ layers, which target_link_libraries resolves.)
foreach(layer ${BIGRASP_LAYERS})
  if(EXISTS ${CMAKE_SOURCE_DIR}/src/${layer}/CMakeLists.txt)
    add_subdirectory(src/${layer})
  endif()
endforeach()
add_subdirectory(kernels)
if(EXISTS ${CMAKE_SOURCE_DIR}/db/CMakeLists.txt)
  add_subdirectory(db)
endif()
if(TARGET bigrasp_db)
  add_subdirectory(src/interop)  # above db and kinematics: other tools' formats (db export --format acronym ...)
endif()
if(BIGRASP_MUJOCO)
  if(NOT mujoco_FOUND OR NOT BULLET_HACD_INCLUDE_DIR OR NOT BULLET_HACD_LIBRARY)
    message(FATAL_ERROR "BIGRASP_MUJOCO=ON but MuJoCo or HACD is missing: install libmujoco-dev and "
                        "libbullet-extras-dev (scripts/setup.sh) or configure with -DBIGRASP_MUJOCO=OFF")
  endif()
  add_subdirectory(src/physics)  # above grasp and db
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/src/pipeline/CMakeLists.txt AND TARGET bigrasp_db)
  add_subdirectory(src/pipeline)  # above planner and db
endif()
add_subdirectory(data)
add_subdirectory(tools)
if(BIGRASP_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "BIGRASP_PYTHON=ON but pybind11 is missing: install pybind11-dev python3-dev "
                        "(scripts/setup.sh) or configure with -DBIGRASP_PYTHON=OFF")
  endif()
  add_subdirectory(python)  # above pipeline, query and db
endif()

if(BIGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(BIGRASP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(BIGRASP_FUZZ)
  add_subdirectory(tests/fuzz)  # scripts/fuzz.sh
endif()
