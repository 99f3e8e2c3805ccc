# physics: convex pieces; the MuJoCo check on zoo robots and ARMAR-III planned through the CLI
# (the CLI's validate command: tests/tools/validate_cli_test.cc).
bigrasp_add_test(test_physics SOURCES convex_pieces_test.cc physics_hold_test.cc
  LIBS bigrasp_physics bigrasp_db bigrasp_kinematics bigrasp_geometry bigrasp_core)
add_dependencies(test_physics bigrasp)
