bigrasp_add_test(test_grasp SOURCES wrench_space_test.cc wrench_epa_test.cc hand_model_test.cc hand_collision_test.cc hand_closing_test.cc hand_closing_object_test.cc palm_candidates_test.cc
          ../kinematics/alloc_counter.cc LIBS bigrasp_grasp)
