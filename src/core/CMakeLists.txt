# core: poses, errors, seeded RNG, hashing, version. Depends on Eigen only (OpenSSL privately for SHA-256).
add_library(bigrasp_core
  error.cc
  pose.cc
  hash.cc
  version.cc
  strings.cc
)
target_include_directories(bigrasp_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_core PUBLIC Eigen3::Eigen PRIVATE OpenSSL::Crypto bigrasp_warnings)
target_compile_definitions(bigrasp_core PRIVATE BIGRASP_GIT_SHA="${BIGRASP_GIT_SHA}"
                           BIGRASP_VERSION="${PROJECT_VERSION}")
