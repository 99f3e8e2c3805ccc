# The pipeline layer in-process: run identity, libraries and shards, MPI wire format, PlanObject
# into a DbSink (determinism by object, resume, run identity after an option change).
bigrasp_add_test(test_pipeline
  THREADED "PlanObject.*"  # PlanObject / PlanLibrary with 1 and 2 planner threads into a DbSink
  SOURCES run_spec_test.cc run_spec_fields_test.cc library_test.cc wire_test.cc plan_object_test.cc
  LIBS bigrasp_pipeline bigrasp_db bigrasp_core)
