# raycast: first-hit ray queries over a triangle mesh (Embree 3, private).
add_library(bigrasp_raycast ray_scene.cc)
target_include_directories(bigrasp_raycast PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_raycast PUBLIC bigrasp_geometry PRIVATE embree bigrasp_warnings)
