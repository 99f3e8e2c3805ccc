#include "render/image.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "core/rng.h"

namespace bigrasp::render {
namespace {

TEST(Image, SetGetClampsAndQuantises) {
  Image im(4, 3, Vec3(0.0, 0.0, 0.0));
  im.Set(1, 2, Vec3(1.5, -0.2, 0.5));
  const Vec3 c = im.Get(1, 2);
  EXPECT_DOUBLE_EQ(c.x(), 1.0);
  EXPECT_DOUBLE_EQ(c.y(), 0.0);
  EXPECT_NEAR(c.z(), 0.5, 0.5 / 255.0);
  im.Set(-1, 0, Vec3(1, 1, 1));  // outside: ignored
  im.Set(4, 0, Vec3(1, 1, 1));
  EXPECT_EQ(im.Get(0, 0), Vec3::Zero());
  EXPECT_THROW(im.Get(4, 0), InternalError);
}

TEST(Image, PasteClips) {
  Image dst(5, 5, Vec3(0, 0, 0));
  Image src(3, 3, Vec3(1, 0, 0));
  dst.Paste(src, 3, -1);
  EXPECT_EQ(dst.Get(3, 0), Vec3(1, 0, 0));
  EXPECT_EQ(dst.Get(4, 1), Vec3(1, 0, 0));
  EXPECT_EQ(dst.Get(4, 2), Vec3(0, 0, 0));
  EXPECT_EQ(dst.Get(2, 0), Vec3(0, 0, 0));
}

TEST(Png, RoundTripIsBitExact) {
  Image im(37, 23);
  Rng rng(7);
  for (auto& b : im.rgb) b = static_cast<uint8_t>(rng.NextU64() & 0xFF);
  const std::string path = std::string(BIGRASP_BINARY_DIR) + "/render_test_roundtrip.png";
  WritePng(im, path);
  const Image back = ReadPng(path);
  EXPECT_EQ(back.width, im.width);
  EXPECT_EQ(back.height, im.height);
  EXPECT_EQ(back.rgb, im.rgb);
}

TEST(Png, UnwritablePathNamesThePath) {
  const std::string path = "/nonexistent-dir-bigrasp/out.png";
  try {
    WritePng(Image(2, 2), path);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("write png '" + path + "'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WritePng(Image(), std::string(BIGRASP_BINARY_DIR) + "/empty.png"), Error);
}

TEST(Png, ReadMissingOrBadFileNamesThePath) {
  const std::string missing = "/nonexistent-dir-bigrasp/in.png";
  try {
    ReadPng(missing);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("read png '" + missing + "'"), std::string::npos) << e.what();
  }
  const std::string not_png = std::string(BIGRASP_SOURCE_DIR) + "/tests/render/image_test.cc";
  EXPECT_THROW(ReadPng(not_png), Error);
}

}  // namespace
}  // namespace bigrasp::render
