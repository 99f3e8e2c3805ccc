# grasp: contacts, grasp wrench space, hand model, hand closing (hand_closing_*.cc), palm candidates.
# Add new source files of this layer to BIGRASP_GRASP_SOURCES; add their dependencies below.
set(BIGRASP_GRASP_SOURCES
  wrench_space.cc
  wrench_epa.cc
  hand_model.cc
  hand_collision.cc
  hand_closing_object.cc
  hand_closing_fast.cc
  hand_closing_reference.cc
  hand_closing_contact.cc
  hand_closing_checks.cc
  palm_candidates.cc
)
add_library(bigrasp_grasp ${BIGRASP_GRASP_SOURCES})
target_include_directories(bigrasp_grasp PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_grasp
  PUBLIC bigrasp_core bigrasp_kinematics bigrasp_geometry bigrasp_raycast bigrasp_medial
  PRIVATE bigrasp_collision PkgConfig::QHULL_R bigrasp_warnings)
