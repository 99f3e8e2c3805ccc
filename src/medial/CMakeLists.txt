# medial: medial axis as inscribed spheres (CGAL Delaunay, private), grid of medial spheres, grasp candidates.
add_library(bigrasp_medial sphere_grid.cc medial_axis.cc candidates.cc)
target_include_directories(bigrasp_medial PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_medial PUBLIC bigrasp_geometry PRIVATE CGAL::CGAL TBB::tbb bigrasp_warnings)
