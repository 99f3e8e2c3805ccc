bigrasp_add_test(test_reach
  THREADED "ReachMap.BuildIsDeterministicAcrossThreadCounts:ReachMapIo.RoundTripKeepsEverything"  # sampling threads
  SOURCES so3_grid_test.cc count_table_test.cc compact_count_table_test.cc reach_map_test.cc reach_map_io_test.cc chain_fk_test.cc
  LIBS bigrasp_reach)
