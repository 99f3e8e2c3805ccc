# interop: the database in other tools' formats (exports.h: ACRONYM HDF5, BimanGrasp .npz, MoveIt
# YAML). On core, geometry, kinematics and db. HDF5 (libhdf5-dev) is optional: without it
# --format acronym says so.
add_library(bigrasp_interop
  npz.cc
  exports.cc
  acronym_h5.cc
  gltf.cc
)
target_include_directories(bigrasp_interop PUBLIC ${CMAKE_SOURCE_DIR})
find_package(yaml-cpp REQUIRED)
target_link_libraries(bigrasp_interop
  PUBLIC bigrasp_db bigrasp_kinematics bigrasp_geometry bigrasp_core
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json bigrasp_warnings)
find_package(HDF5 COMPONENTS C)
if(HDF5_FOUND)
  target_include_directories(bigrasp_interop SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(bigrasp_interop PRIVATE ${HDF5_LIBRARIES})
  target_compile_definitions(bigrasp_interop PRIVATE BIGRASP_HAVE_HDF5 ${HDF5_DEFINITIONS})
endif()
