# Bundled data: the ARMAR-III-like robot (data/robots/armar3) and generated objects (data/objects).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/objects/CMakeLists.txt)
  add_subdirectory(objects)
endif()
