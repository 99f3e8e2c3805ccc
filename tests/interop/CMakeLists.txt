bigrasp_add_test(test_interop
  SOURCES npz_test.cc gltf_test.cc
  LIBS bigrasp_interop bigrasp_geometry nlohmann_json::nlohmann_json)
