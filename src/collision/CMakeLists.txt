# collision: FCL-backed collision/distance queries, collision worlds, and the robot-object scene
# (scene_collision: one for the planner and the query). FCL stays PRIVATE (pimpl).
add_library(bigrasp_collision
  collision.cc
  robot_collision.cc
  scene_collision.cc
)
target_include_directories(bigrasp_collision PUBLIC ${CMAKE_SOURCE_DIR}/src)
# fcl.pc adds -std=c++11 to the compile flags, which would override C++17: use only its include
# directories and libraries.
get_target_property(_fcl_inc PkgConfig::FCL INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(_fcl_libs PkgConfig::FCL INTERFACE_LINK_LIBRARIES)
target_include_directories(bigrasp_collision SYSTEM PRIVATE ${_fcl_inc})
target_link_libraries(bigrasp_collision
  PUBLIC bigrasp_core bigrasp_geometry bigrasp_kinematics
  PRIVATE ${_fcl_libs} bigrasp_warnings)
