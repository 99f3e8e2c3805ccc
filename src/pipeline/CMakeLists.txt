# pipeline: library runs above planner and db (run spec and identity, object libraries and shards,
# PlanObject into a GraspSink, record converters); shared by the CLI, the MPI driver and the tests.
add_library(bigrasp_pipeline
  convert.cc
  grasp_sink.cc
  library.cc
  plan_object.cc
  run_spec.cc
)
target_link_libraries(bigrasp_pipeline
  PUBLIC bigrasp_planner bigrasp_db bigrasp_reach nlohmann_json::nlohmann_json
  PRIVATE bigrasp_warnings)
