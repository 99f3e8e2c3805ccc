bigrasp_add_test(test_geometry
  THREADED "DistanceBound.SameResultForAnyThreadCount"  # TBB block loop
  SOURCES primitives_test.cc mesh_io_test.cc mesh_analysis_test.cc mesh_repair_test.cc winding_number_test.cc
    distance_bound_test.cc stable_poses_test.cc
  LIBS bigrasp_geometry assimp::assimp)
