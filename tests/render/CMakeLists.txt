bigrasp_add_test(test_render
  THREADED "RenderScene.*"  # the TBB tile loop of the ray tracer
  SOURCES image_test.cc colormap_test.cc camera_test.cc scene_test.cc renderer_test.cc draw2d_test.cc
  LIBS bigrasp_render TBB::tbb)
target_include_directories(test_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)

# Demo picture and timing (not a test): build-render/tests/render/render_demo
add_executable(render_demo render_demo.cc)
target_link_libraries(render_demo PRIVATE bigrasp_render bigrasp_warnings)
target_include_directories(render_demo PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(render_demo PRIVATE BIGRASP_BINARY_DIR="${CMAKE_BINARY_DIR}"
                           BIGRASP_SHARED_DATA="${BIGRASP_SHARED_DATA}")
