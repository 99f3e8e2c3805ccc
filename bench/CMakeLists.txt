# Benchmarks (Google Benchmark or documented harnesses). Never part of the pass/fail tests.
# Run: scripts/bench.sh (writes docs/bench/*.md).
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
