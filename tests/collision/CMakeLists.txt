bigrasp_add_test(test_collision SOURCES collision_test.cc robot_collision_test.cc LIBS bigrasp_collision bigrasp_kinematics)
# The robot-object scene of the planner and the query (ARMAR-III, a bar); counts allocations.
bigrasp_add_test(test_scene_collision SOURCES scene_collision_test.cc ../kinematics/alloc_counter.cc
  LIBS bigrasp_collision bigrasp_kinematics bigrasp_geometry)
