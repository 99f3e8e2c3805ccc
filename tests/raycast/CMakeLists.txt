bigrasp_add_test(test_raycast SOURCES ray_scene_test.cc LIBS bigrasp_raycast)
