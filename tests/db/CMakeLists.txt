bigrasp_add_test(test_db
  THREADED "GraspWriter.*"  # pushers on several threads, the writer thread
  SOURCES records_test.cc grasp_db_test.cc grasp_writer_test.cc digest_test.cc merge_test.cc physics_table_test.cc grasp_columns_test.cc
  LIBS bigrasp_db SQLite::SQLite3 nlohmann_json::nlohmann_json)
