bigrasp_add_test(test_raycast THREADED "RayScene.ConcurrentQueriesMatchSerial" SOURCES ray_scene_test.cc LIBS bigrasp_raycast)
