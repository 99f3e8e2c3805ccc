# reach: 6D reachability maps (paper Sec. II-A). The core map (reach_map, so3_grid, count_table, compact_count_table) is
# robot-independent; robot_maps wires it to a robot profile's chains (bigrasp_kinematics).
# TBB, zstd and nlohmann-json are private dependencies.
add_library(bigrasp_reach
  so3_grid.cc
  count_table.cc
  compact_count_table.cc
  reach_map.cc
  reach_map_io.cc
  robot_maps.cc
  rest_reach.cc
)
target_include_directories(bigrasp_reach PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_reach
  PUBLIC bigrasp_core bigrasp_kinematics bigrasp_kernels
  PRIVATE TBB::tbb PkgConfig::ZSTD nlohmann_json::nlohmann_json bigrasp_warnings)
