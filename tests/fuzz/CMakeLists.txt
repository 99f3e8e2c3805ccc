# libFuzzer harnesses (BIGRASP_FUZZ=ON, clang; run them with scripts/fuzz.sh). The project's
# libraries are already compiled with -fsanitize=fuzzer-no-link,address,undefined (CMakeLists.txt);
# each harness links libFuzzer's main. fuzz_make_seeds writes the seed corpora.
function(bigrasp_add_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} bigrasp_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endfunction()

bigrasp_add_fuzzer(fuzz_mesh bigrasp_geometry)
bigrasp_add_fuzzer(fuzz_robot bigrasp_kinematics)
bigrasp_add_fuzzer(fuzz_reach_map bigrasp_reach bigrasp_core)
bigrasp_add_fuzzer(fuzz_grasp_db bigrasp_db)

add_executable(fuzz_make_seeds make_seeds.cc)
target_link_libraries(fuzz_make_seeds PRIVATE bigrasp_geometry bigrasp_reach bigrasp_db bigrasp_warnings)
target_include_directories(fuzz_make_seeds PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(fuzz_make_seeds PRIVATE BIGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   BIGRASP_BINARY_DIR="${CMAKE_BINARY_DIR}")
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
