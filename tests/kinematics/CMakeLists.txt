bigrasp_add_test(test_kinematics
  SOURCES robot_model_test.cc robot_profile_test.cc chain_test.cc ik_test.cc manipulability_test.cc
          fk_crosscheck_test.cc
          alloc_counter.cc
  LIBS bigrasp_kinematics bigrasp_kernels bigrasp_reach)
