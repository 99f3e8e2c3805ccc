# Generator of the bundled objects (the committed *.obj files here were written by it):
#   cmake --build BUILD --target bigrasp_make_objects && BUILD/bigrasp_make_objects data/objects
add_executable(bigrasp_make_objects make_objects.cc)
target_link_libraries(bigrasp_make_objects PRIVATE bigrasp_geometry bigrasp_warnings)
set_target_properties(bigrasp_make_objects PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
