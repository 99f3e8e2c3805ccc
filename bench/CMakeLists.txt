# Benchmarks (Google Benchmark or documented harnesses). Never part of the pass/fail tests.
# Run: scripts/bench.sh [PAGE...] (writes docs/bench/*.md from each page generator bench/<dir>/PAGE.page.sh).
get_filename_component(BIGRASP_SHARED_DATA ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
function(bigrasp_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} bigrasp_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    BIGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    BIGRASP_SHARED_DATA="${BIGRASP_SHARED_DATA}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()
file(GLOB BIGRASP_BENCH_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${BIGRASP_BENCH_DIRS})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
# CI check (ctest bench_pages; reads files only, runs no benchmark): every docs/bench/*.md is
# written by scripts/bench.sh from a generator bench/*/P.page.sh and names the 12-hex SHA it ran.
if(BIGRASP_BUILD_TESTS)
  add_test(NAME bench_pages COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/bench_pages_check.sh ${CMAKE_SOURCE_DIR})
  add_test(NAME bench_pages_seal COMMAND bash ${CMAKE_SOURCE_DIR}/tests/tools/bench_pages_seal_test.sh ${CMAKE_SOURCE_DIR})
endif()
