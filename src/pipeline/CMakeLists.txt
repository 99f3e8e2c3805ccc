# pipeline: library runs above planner and db (run spec and identity, object libraries and shards,
# PlanObject into a GraspSink, record converters); shared by the CLI, the MPI driver and the tests.
add_library(bigrasp_pipeline
  convert.cc
  grasp_sink.cc
  library.cc
  plan_object.cc
  run_spec.cc
  wire.cc
)
target_link_libraries(bigrasp_pipeline
  PUBLIC bigrasp_planner bigrasp_db bigrasp_reach nlohmann_json::nlohmann_json
  PRIVATE bigrasp_warnings)
if(BIGRASP_MPI)
  # plan --mpi (pipeline/mpi_driver.h); without it the CLI says the build has no MPI.
  target_sources(bigrasp_pipeline PRIVATE mpi_driver.cc)
  target_link_libraries(bigrasp_pipeline PRIVATE MPI::MPI_C)
  # The C API only (Open MPI's mpi.h would otherwise pull in the deprecated C++ bindings).
  set_source_files_properties(mpi_driver.cc PROPERTIES COMPILE_DEFINITIONS "OMPI_SKIP_MPICXX=1;MPICH_SKIP_MPICXX=1")
  target_compile_definitions(bigrasp_pipeline PUBLIC BIGRASP_HAVE_MPI)
endif()
if(TARGET bigrasp_physics)
  # plan --validate (the physics check of each grasp before it is stored); without it the CLI says so.
  target_link_libraries(bigrasp_pipeline PRIVATE bigrasp_physics)
endif()
