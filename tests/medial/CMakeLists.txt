bigrasp_add_test(test_medial
  THREADED "Candidates.DeterministicForASeed:Candidates.SameResultWithOneThread"  # TBB loops
  SOURCES sphere_grid_test.cc medial_axis_test.cc candidates_test.cc
  LIBS bigrasp_medial TBB::tbb)
