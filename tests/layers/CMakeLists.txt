# The layer table: includes and link edges of every layer against tests/layers/check_layers.cmake.
add_test(NAME layers.include_and_link_edges
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
# The check can fail: a fixture tree whose core includes geometry must be reported.
add_test(NAME layers.check_reports_a_violation
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fixture -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
set_tests_properties(layers.check_reports_a_violation PROPERTIES
  PASS_REGULAR_EXPRESSION "layer violation: src/core/pose.h \\(layer core\\) includes geometry/")
