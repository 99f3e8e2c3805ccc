bigrasp_add_test(test_planner
  SOURCES manipulability_opt_test.cc manipulability_cluster_test.cc planner_test.cc
  LIBS bigrasp_planner bigrasp_geometry)
bigrasp_add_test(test_robot_check SOURCES robot_check_test.cc LIBS bigrasp_planner bigrasp_grasp)
bigrasp_add_test(test_progress SOURCES progress_test.cc LIBS bigrasp_planner)
