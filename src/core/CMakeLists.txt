# core: poses, errors, seeded RNG, hashing, version. Depends on Eigen only (OpenSSL privately for SHA-256).
# git_sha.cc is generated at build time (not configure time) by cmake/git_sha.cmake, so GitSha() names
# the commit that was compiled (+ "-dirty" for local changes); it is rewritten only when the SHA changes.
set(BIGRASP_GIT_SHA_CC ${CMAKE_CURRENT_BINARY_DIR}/git_sha.cc)
add_custom_target(bigrasp_git_sha
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${BIGRASP_GIT_SHA_CC}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_sha.cmake
  BYPRODUCTS ${BIGRASP_GIT_SHA_CC}
  COMMENT "git SHA for GitSha()"
  VERBATIM)
add_library(bigrasp_core
  error.cc
  pose.cc
  hash.cc
  version.cc
  strings.cc
  ${BIGRASP_GIT_SHA_CC}
)
add_dependencies(bigrasp_core bigrasp_git_sha)
target_include_directories(bigrasp_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(bigrasp_core PUBLIC Eigen3::Eigen PRIVATE OpenSSL::Crypto bigrasp_warnings)
target_compile_definitions(bigrasp_core PRIVATE BIGRASP_VERSION="${PROJECT_VERSION}")
