# One gtest executable per layer (tests/<layer>/), one test file per source file.
# Tests read third-party data from ../shared/data (BIGRASP_SHARED_DATA) and bundled data from data/.
get_filename_component(BIGRASP_SHARED_DATA ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
# THREADED: a gtest filter (Suite.Name patterns joined by ':') of the executable's tests that run
# threads of the project (thread pool, TBB loops, the grasp writer); they get the ctest LABEL
# `threaded`, which scripts/sanitize.sh tsan runs (ctest -L threaded), and the executable joins the
# target bigrasp_threaded_tests (what the TSan build compiles).
# (The tests the CI's quicker ASan+UBSan pass leaves out are listed by name in
# tests/sanitizers/asan_ci_skip.txt, not labelled here: a label per filter cannot overlap THREADED.)
add_custom_target(bigrasp_threaded_tests)
set(BIGRASP_TEST_TMPDIR ${CMAKE_BINARY_DIR}/test-tmp/)
file(MAKE_DIRECTORY ${BIGRASP_TEST_TMPDIR})

function(bigrasp_add_test name)
  cmake_parse_arguments(T "" "THREADED" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main bigrasp_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    BIGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    BIGRASP_SHARED_DATA="${BIGRASP_SHARED_DATA}"
    BIGRASP_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # ::testing::TempDir() is this build tree's test-tmp/ (TEST_TMPDIR), not the machine's /tmp: tests
  # name their scratch folders by test, so two suites run at once from two build trees (Release and
  # ASan, a CI clone beside a work tree) would otherwise write the same files.
  set(env "TEST_TMPDIR=${BIGRASP_TEST_TMPDIR}")
  # One discovery for the threaded tests (their gtest filter) and one for the rest (the negated filter).
  if(T_THREADED)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${T_THREADED}"
                         PROPERTIES TIMEOUT 900 LABELS threaded ENVIRONMENT "${env}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${T_THREADED}" PROPERTIES TIMEOUT 900 ENVIRONMENT "${env}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 ENVIRONMENT "${env}")
  endif()
  if(T_THREADED)
    add_dependencies(bigrasp_threaded_tests ${name})
  endif()
endfunction()

foreach(layer core kinematics geometry raycast collision robot_setup medial render grasp reach planner db interop pipeline query tools layers)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
if(TARGET bigrasp_physics)
  add_subdirectory(physics)
endif()
if(TARGET _bigrasp)
  add_subdirectory(python)  # the Python module's pytest files (python/, docs/python.md)
endif()

# The generated robot zoo as files (tests/data/robot_zoo.h), for the robots benchmark page.
add_executable(bigrasp_write_zoo data/write_zoo.cc)
target_include_directories(bigrasp_write_zoo PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(bigrasp_write_zoo PRIVATE bigrasp_warnings)
set_target_properties(bigrasp_write_zoo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
