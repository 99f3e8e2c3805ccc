bigrasp_add_test(test_query
  SOURCES query_test.cc cmd_query_test.cc recheck_test.cc real_robots_test.cc placement_verify_test.cc
          palm_grasps_test.cc
  LIBS bigrasp_pipeline bigrasp_query bigrasp_planner bigrasp_collision bigrasp_medial bigrasp_geometry SQLite::SQLite3)
# cmd_query_test.cc runs build/bigrasp as a subprocess.
add_dependencies(test_query bigrasp)
# plan --rest: the projected base map against a brute force, planned grasps reachable at rest,
# the query's resting-pose match, the CLI's argument errors (runs build/bigrasp).
bigrasp_add_test(test_rest SOURCES rest_test.cc
  LIBS bigrasp_pipeline bigrasp_query bigrasp_planner bigrasp_geometry)
add_dependencies(test_rest bigrasp)
