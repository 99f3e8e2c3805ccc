# physics: the MuJoCo check of stored grasps (grasp_physics) and the object's convex pieces
# (convex_pieces: HACD from libbullet-extras-dev, hulls by geometry/convex_hull.h). Built only with BIGRASP_MUJOCO.
add_library(bigrasp_physics
  convex_pieces.cc
  grasp_physics.cc
  validate.cc
)
target_include_directories(bigrasp_physics PUBLIC ${CMAKE_SOURCE_DIR}/src)
# HACD's headers warn under -Wdeprecated-copy: include them as system headers.
target_include_directories(bigrasp_physics SYSTEM PRIVATE ${BULLET_HACD_INCLUDE_DIR})
target_link_libraries(bigrasp_physics
  PUBLIC bigrasp_core bigrasp_geometry bigrasp_kinematics bigrasp_db
  PRIVATE bigrasp_grasp bigrasp_collision mujoco::mujoco ${BULLET_HACD_LIBRARY}
          nlohmann_json::nlohmann_json TBB::tbb bigrasp_warnings)
target_compile_definitions(bigrasp_physics PUBLIC BIGRASP_HAVE_MUJOCO)
