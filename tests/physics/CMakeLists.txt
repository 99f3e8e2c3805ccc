# physics: convex pieces (the MuJoCo check itself is tested through the CLI: tests/tools/validate_cli_test.cc).
bigrasp_add_test(test_physics SOURCES convex_pieces_test.cc LIBS bigrasp_physics bigrasp_geometry bigrasp_core)
