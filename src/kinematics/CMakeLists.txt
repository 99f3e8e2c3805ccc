# kinematics: URDF robot model, robot profiles, serial chains (FK, Jacobian), IK, manipulability.
# urdfdom and nlohmann-json are private dependencies (their types never appear in the headers).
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
  PRIVATE PkgConfig::URDFDOM nlohmann_json::nlohmann_json bigrasp_warnings)
