# robot_setup: `bigrasp robot init`: arm and hand guesses from a URDF (+ SRDF), grasp frames and
# MoveIt-style disabled collision pairs; and `bigrasp robot check` (robot_check.h: the hands closed
# and pressed as the planner does, on test objects). TinyXML (urdfdom's own XML parser, installed with
# liburdfdom-dev) reads and writes SRDF; it and nlohmann-json stay private.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
add_library(bigrasp_robot_setup
  arm_finder.cc
  collision_setup.cc
  hand_analysis.cc
  link_geometry.cc
  profile_draft.cc
  robot_check.cc
  srdf.cc
)
target_include_directories(bigrasp_robot_setup PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_robot_setup
  PUBLIC bigrasp_core bigrasp_kinematics bigrasp_geometry bigrasp_collision bigrasp_grasp bigrasp_planner
  PRIVATE bigrasp_raycast PkgConfig::TINYXML nlohmann_json::nlohmann_json TBB::tbb bigrasp_warnings)
