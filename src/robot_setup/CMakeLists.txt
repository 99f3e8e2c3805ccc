# robot_setup: `bigrasp robot init`: arm and hand guesses from a URDF (+ SRDF), grasp frames and
# MoveIt-style disabled collision pairs. TinyXML (urdfdom's own XML parser, installed with
# liburdfdom-dev) reads and writes SRDF; it and nlohmann-json stay private.
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
add_library(bigrasp_robot_setup
  arm_finder.cc
  collision_setup.cc
  hand_analysis.cc
  link_geometry.cc
  profile_draft.cc
  srdf.cc
)
target_include_directories(bigrasp_robot_setup PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_robot_setup
  PUBLIC bigrasp_core bigrasp_kinematics bigrasp_geometry bigrasp_collision
  PRIVATE PkgConfig::TINYXML nlohmann_json::nlohmann_json TBB::tbb bigrasp_warnings)
