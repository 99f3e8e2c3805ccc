# geometry: triangle meshes, object mesh repair (CGAL hole filling, private), primitives, mesh loading (assimp, private), mesh analysis, winding numbers,
# stable resting poses and 3D convex hulls (qhull, private).
add_library(bigrasp_geometry
  primitives.cc
  mesh_io.cc
  mesh_precheck.cc
  mesh_analysis.cc
  mesh_repair.cc
  winding_number.cc
  distance_bound.cc
  stable_poses.cc
  convex_hull.cc
)
target_include_directories(bigrasp_geometry PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_geometry PUBLIC bigrasp_core PRIVATE assimp::assimp CGAL::CGAL TBB::tbb PkgConfig::QHULL_R bigrasp_warnings)
