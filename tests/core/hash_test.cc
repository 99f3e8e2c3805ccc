#include "core/hash.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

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

// The streamed file hash equals the hash of the content, for files of 0 bytes, exactly one 1 MiB
// chunk, and several chunks with a partial last one; an unreadable file is an error naming it.
TEST(Hash, FileHashIsTheContentHashAcrossChunkBoundaries) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bigrasp_hash_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const size_t size : {size_t{0}, size_t{1}, size_t{1} << 20, (size_t{3} << 20) + 12345}) {
    std::string content(size, '\0');
    for (size_t i = 0; i < size; ++i) content[i] = static_cast<char>((i * 2654435761u) >> 13);
    const std::string path = (dir / ("f" + std::to_string(size))).string();
    std::ofstream(path, std::ios::binary) << content;
    EXPECT_EQ(Sha256File(path), Sha256Hex(content)) << size << " bytes";
  }
  EXPECT_EQ(Sha256File((dir / "f0").string()), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  try {
    Sha256File((dir / "missing.obj").string());
    ADD_FAILURE() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.obj'"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace bigrasp
