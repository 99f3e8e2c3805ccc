# query: the online phase (reachable grasps for an object pose, whole-body solve with its final
# collision check (collision layer, FCL inside), base placement).
# Sits above db and planner; the bigrasp_db target is defined later (db/ is added after the src/
# layers), which target_link_libraries resolves at generate time.
add_library(bigrasp_query
  base_placement.cc
  grasp_summaries.cc
  query.cc
  recheck.cc
  whole_body.cc
)
target_link_libraries(bigrasp_query
  PUBLIC bigrasp_db bigrasp_planner bigrasp_reach bigrasp_kinematics bigrasp_geometry bigrasp_collision
  PRIVATE bigrasp_grasp nlohmann_json::nlohmann_json bigrasp_warnings)
