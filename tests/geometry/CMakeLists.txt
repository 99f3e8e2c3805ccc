bigrasp_add_test(test_geometry
  THREADED "DistanceBound.SameResultForAnyThreadCount"  # TBB block loop
  # 10^5 random points against a brute-force distance each: 20+ minutes under ASan on a loaded machine
  SLOW_UNDER_ASAN "DistanceBound.RigorousAndTightOnSphere:DistanceBound.RigorousAndTightOnRevolution:DistanceBound.RigorousAndTightOnSharedObjects"
  SOURCES primitives_test.cc mesh_io_test.cc mesh_analysis_test.cc winding_number_test.cc
    distance_bound_test.cc stable_poses_test.cc
  LIBS bigrasp_geometry assimp::assimp)
