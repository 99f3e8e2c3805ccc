bigrasp_add_test(test_planner
  THREADED "Planner.SameSeedSameGraspsWithOneOrTwoThreads"  # the thread pool; its fixture samples the reach map in threads
  SOURCES manipulability_opt_test.cc manipulability_cluster_test.cc planner_test.cc reference_scene.cc
    inward_copy_test.cc
  LIBS bigrasp_planner bigrasp_geometry)
# reference_scene.cc re-checks planned grasps with FCL used directly (not through collision/). fcl.pc
# adds -std=c++11 to the compile flags: use only its include directories and libraries.
get_target_property(_fcl_inc PkgConfig::FCL INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(_fcl_libs PkgConfig::FCL INTERFACE_LINK_LIBRARIES)
target_include_directories(test_planner SYSTEM PRIVATE ${_fcl_inc})
target_link_libraries(test_planner PRIVATE ${_fcl_libs})
bigrasp_add_test(test_progress SOURCES progress_test.cc LIBS bigrasp_planner)
