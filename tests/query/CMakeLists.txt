bigrasp_add_test(test_query
  SOURCES query_test.cc
  LIBS bigrasp_query bigrasp_planner bigrasp_medial bigrasp_geometry SQLite::SQLite3)
