# planner: Algorithm 1 (pair search), Algorithm 2 (manipulability optimisation), manipulability
# clusters, and the thread-pooled, deterministic run over attempts.
add_library(bigrasp_planner
  bimanual_kinematics.cc
  manipulability_opt.cc
  manipulability_cluster.cc
)
target_link_libraries(bigrasp_planner
  PUBLIC bigrasp_kinematics
  PRIVATE bigrasp_warnings)
