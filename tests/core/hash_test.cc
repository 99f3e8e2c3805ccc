#include "core/hash.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace bigrasp {
namespace {

TEST(Hash, KnownVector) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Hash, MissingFileNamesTheFile) {
  try {
    ReadFile("/nonexistent/file.urdf");
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/file.urdf'"), std::string::npos);
  }
}

}  // namespace
}  // namespace bigrasp
