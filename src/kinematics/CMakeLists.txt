# kinematics: URDF robot model, robot profiles, serial chains (FK, Jacobian), IK, manipulability.
# urdfdom, TinyXML (urdfdom's own XML parser: the joint graph is checked before urdfdom builds its
# tree) and nlohmann-json are private dependencies (their types never appear in the headers).
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
add_library(bigrasp_kinematics
  robot_model.cc
  robot_profile.cc
  chain.cc
  ik.cc
  manipulability.cc
)
target_include_directories(bigrasp_kinematics PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_kinematics
  PUBLIC bigrasp_core
  PRIVATE PkgConfig::URDFDOM PkgConfig::TINYXML nlohmann_json::nlohmann_json bigrasp_warnings)
