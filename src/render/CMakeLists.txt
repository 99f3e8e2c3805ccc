# render: ray-traced pictures (Embree 3) and 2D compositing, written as PNG (libpng).
# Depends on core and geometry (TriangleMesh); Embree, TBB and libpng are private.
add_library(bigrasp_render
  image.cc
  colormap.cc
  camera.cc
  scene.cc
  renderer.cc
  draw2d.cc
)
target_include_directories(bigrasp_render PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_render PUBLIC bigrasp_core PRIVATE embree TBB::tbb PNG::PNG bigrasp_warnings)
if(TARGET bigrasp_geometry)
  target_link_libraries(bigrasp_render PUBLIC bigrasp_geometry)
endif()
