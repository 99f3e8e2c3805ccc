bigrasp_add_test(test_grasp SOURCES wrench_space_test.cc LIBS bigrasp_grasp)
