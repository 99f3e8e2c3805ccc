# geometry: triangle meshes, primitives, mesh loading (assimp, private), mesh analysis, winding numbers.
add_library(bigrasp_geometry
  primitives.cc
)
target_include_directories(bigrasp_geometry PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_geometry PUBLIC bigrasp_core PRIVATE bigrasp_warnings)
