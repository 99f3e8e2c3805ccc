# planner: Algorithm 1 (pair search), Algorithm 2 (manipulability optimisation), manipulability
# clusters, and the thread-pooled, deterministic run over attempts.
add_library(bigrasp_planner
  bimanual_kinematics.cc
  manipulability_opt.cc
  manipulability_cluster.cc
  object_setup.cc
  planner.cc
  progress.cc
  run_planner.cc
)
target_link_libraries(bigrasp_planner
  PUBLIC bigrasp_kinematics bigrasp_geometry bigrasp_medial bigrasp_grasp bigrasp_reach
  PRIVATE bigrasp_raycast bigrasp_collision TBB::tbb bigrasp_warnings)
