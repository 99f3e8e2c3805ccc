bigrasp_add_test(test_core SOURCES rng_test.cc pose_test.cc hash_test.cc LIBS bigrasp_core)
