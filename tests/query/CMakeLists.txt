bigrasp_add_test(test_query
  SOURCES query_test.cc cmd_query_test.cc recheck_test.cc real_robots_test.cc placement_verify_test.cc
          palm_grasps_test.cc
  LIBS bigrasp_pipeline bigrasp_query bigrasp_planner bigrasp_collision bigrasp_medial bigrasp_geometry SQLite::SQLite3)
# cmd_query_test.cc runs build/bigrasp as a subprocess.
add_dependencies(test_query bigrasp)
# query --base-placement --png: the placement heat map, drawn in the CLI layer (tools/placement_png.cc;
# the query library does not link the renderer).
bigrasp_add_test(test_placement_png SOURCES placement_png_test.cc ${CMAKE_SOURCE_DIR}/tools/placement_png.cc
  LIBS bigrasp_query bigrasp_render bigrasp_core)
# plan --rest: the projected base map against a brute force, planned grasps reachable at rest,
# the query's resting-pose match, the CLI's argument errors (runs build/bigrasp).
bigrasp_add_test(test_rest SOURCES rest_test.cc
  LIBS bigrasp_pipeline bigrasp_query bigrasp_planner bigrasp_geometry)
add_dependencies(test_rest bigrasp)
