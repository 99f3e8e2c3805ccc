# The Python module's tests (python3-pytest), one ctest per test file so that ctest -j runs them in
# parallel. They use the module from build/python and the CLI build/bigrasp (to make the
# databases and maps they read, and as the reference the module must agree with).
foreach(file test_database test_robot test_online test_plan test_errors test_example test_exports test_gltf_report)
  add_test(NAME python.${file}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${BIGRASP_TEST_TMPDIR}pytest_${file}
                   ${CMAKE_CURRENT_SOURCE_DIR}/${file}.py)
  set_tests_properties(python.${file} PROPERTIES TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;BIGRASP_BINARY_DIR=${CMAKE_BINARY_DIR};BIGRASP_SOURCE_DIR=${CMAKE_SOURCE_DIR};BIGRASP_SHARED_DATA=${BIGRASP_SHARED_DATA};TEST_TMPDIR=${BIGRASP_TEST_TMPDIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
