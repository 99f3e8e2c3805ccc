// The .npz / .npy writer (src/interop/npz.h) against the formats' definitions: the CRC-32 check
// value, the .npy v1.0 header (magic, 64-byte aligned dict), the zip's local headers, central
// directory and end record read back by a small reader here. (numpy reads the files in
// tests/python/test_exports.py.)
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "core/error.h"
#include "interop/npz.h"
#include "interop/le_bytes.h"

namespace bigrasp::interop {
namespace {

using testing::U32;
using testing::U16;

TEST(Npz, Crc32CheckValue) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926u);  // the standard check value of CRC-32/ISO-HDLC
  EXPECT_EQ(Crc32(""), 0u);
}

TEST(Npz, NpyHeaderIsVersion1AlignedWithTheShapeAndDtype) {
  const NpyArray a = NpyF64("x", {1, 2, 3, 4, 5, 6}, {2, 3});
  const std::string f = NpyFile(a);
  ASSERT_EQ(f.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const uint32_t hlen = U16(f, 8);
  EXPECT_EQ((10 + hlen) % 64, 0u);
  const std::string header = f.substr(10, hlen);
  EXPECT_EQ(header.back(), '\n');
  EXPECT_NE(header.find("'descr': '<f8'"), std::string::npos) << header;
  EXPECT_NE(header.find("'fortran_order': False"), std::string::npos);
  EXPECT_NE(header.find("'shape': (2, 3)"), std::string::npos) << header;
  ASSERT_EQ(f.size(), 10 + hlen + 48u);
  double v[6];
  std::memcpy(v, f.data() + 10 + hlen, 48);
  EXPECT_EQ(v[5], 6.0);
  EXPECT_NE(NpyFile(NpyI64("n", {7}, {1})).find("'shape': (1,)"), std::string::npos);  // a 1-tuple
  EXPECT_NE(NpyFile(NpyF64("s", {7}, {})).find("'shape': ()"), std::string::npos);
  // Strings: fixed-width UTF-32, the longest decides; UTF-8 decoded.
  const NpyArray s = NpyStrings("names", {"ab", "\xc3\xa9t\xc3\xa9", ""});
  EXPECT_EQ(s.descr, "<U3");
  ASSERT_EQ(s.bytes.size(), 3u * 3 * 4);
  EXPECT_EQ(U32(s.bytes, 12), 0xE9u);  // 'é'
  EXPECT_EQ(U32(s.bytes, 8), 0u);      // "ab" padded
  EXPECT_THROW(NpyF64("bad", {1, 2}, {3}), InternalError);
}

TEST(Npz, ZipMembersReadBackWithTheirCrcs) {
  const std::string dir = ::testing::TempDir() + "/npz";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/a.npz";
  WriteNpz(path, {NpyF64("x", {1.5, 2.5}, {2}), NpyStrings("names", {"left", "right"}), NpyI8("k", {-1, 0, 1}, {3})});
  std::ifstream in(path, std::ios::binary);
  const std::string z((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // End of central directory: the last 22 bytes (no comment).
  ASSERT_GE(z.size(), 22u);
  const size_t end = z.size() - 22;
  ASSERT_EQ(U32(z, end), 0x06054b50u);
  const uint32_t entries = U16(z, end + 10), cd_size = U32(z, end + 12), cd_offset = U32(z, end + 16);
  ASSERT_EQ(entries, 3u);
  EXPECT_EQ(cd_offset + cd_size, end);
  std::map<std::string, std::string> members;
  size_t at = cd_offset;
  for (uint32_t e = 0; e < entries; ++e) {
    ASSERT_EQ(U32(z, at), 0x02014b50u);
    const uint32_t crc = U32(z, at + 16), size = U32(z, at + 20), name_len = U16(z, at + 28),
                   local = U32(z, at + 42);
    EXPECT_EQ(U16(z, at + 10), 0u);  // stored
    const std::string name = z.substr(at + 46, name_len);
    ASSERT_EQ(U32(z, local), 0x04034b50u);
    const size_t data_at = local + 30 + U16(z, local + 26) + U16(z, local + 28);
    const std::string data = z.substr(data_at, size);
    EXPECT_EQ(Crc32(data), crc) << name;
    members[name] = data;
    at += 46 + name_len;
  }
  ASSERT_EQ(members.size(), 3u);
  EXPECT_EQ(members["x.npy"], NpyFile(NpyF64("x", {1.5, 2.5}, {2})));
  EXPECT_EQ(members.count("names.npy"), 1u);
  EXPECT_EQ(members.count("k.npy"), 1u);
  EXPECT_THROW(WriteNpz(dir + "/no/such/dir/b.npz", {}), Error);
}

}  // namespace
}  // namespace bigrasp::interop
