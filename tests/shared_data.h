// Third-party test data: ../shared/data beside the clone (PR2 and YuMi URDFs with meshes, YCB scans,
// COLLADA and STL files). A bare clone has none of it: the tests that need it start with
// BIGRASP_NEEDS_SHARED_DATA(), which skips the test with one message naming the folder. CI sets
// BIGRASP_REQUIRE_SHARED_DATA=1 (.ci/run): there a missing folder fails those tests instead, so
// nothing is skipped where the data is meant to be.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace bigrasp::testing {

inline std::string SharedDataDir() { return BIGRASP_SHARED_DATA; }
inline bool SharedDataPresent() { return std::filesystem::is_directory(SharedDataDir() + "/robots"); }
inline bool SharedDataRequired() {
  const char* e = std::getenv("BIGRASP_REQUIRE_SHARED_DATA");
  return e != nullptr && *e != '\0' && std::string(e) != "0";
}

}  // namespace bigrasp::testing

#define BIGRASP_NEEDS_SHARED_DATA()                                                                    \
  do {                                                                                                 \
    if (!::bigrasp::testing::SharedDataPresent()) {                                                    \
      if (::bigrasp::testing::SharedDataRequired())                                                    \
        FAIL() << "third-party test data missing: " << ::bigrasp::testing::SharedDataDir()            \
               << " (BIGRASP_REQUIRE_SHARED_DATA is set)";                                             \
      GTEST_SKIP() << "third-party test data not found: " << ::bigrasp::testing::SharedDataDir()      \
                   << " (clone the project next to ../shared to run this test)";                       \
    }                                                                                                  \
  } while (0)
