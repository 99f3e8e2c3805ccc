# The physics check's benchmark page (bench/physics/physics.page.sh) and its convex-piece surface
# error table (piece_error).
if(TARGET bigrasp_physics)
  bigrasp_add_bench(piece_error SOURCES piece_error.cc LIBS bigrasp_physics bigrasp_geometry)
endif()
