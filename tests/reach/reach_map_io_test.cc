#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "core/hash.h"
#include "reach/reach_map.h"
#include "reach/toy_chain.h"

namespace bigrasp {
namespace {

std::string TempPath(const std::string& name) { return std::string(BIGRASP_BINARY_DIR) + "/" + name; }

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

ReachMap SmallMap() {
  ReachBuildOptions opt;
  opt.samples = 20000;
  opt.seed = 5;
  opt.threads = 2;
  ReachMapInfo info;
  info.robot = "toy";
  info.profile_sha256 = std::string(64, 'a');
  info.chain = "arms";
  info.frame_a = "L";
  info.frame_b = "R";
  info.software = "test";
  return ReachMap::Build(testing::ToyGrid(), info, testing::ToyChainSampler(), opt);
}

// Expects Load to throw an Error whose message names the file and contains `needle`.
void ExpectLoadError(const std::string& path, const std::string& needle, const std::string& profile = "",
                     const std::string& chain = "") {
  try {
    ReachMap::Load(path, profile, chain);
    FAIL() << "expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("load reach map '" + path + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(ReachMapIo, RoundTripKeepsEverything) {
  const ReachMap map = SmallMap();
  const std::string path = TempPath("reach_roundtrip.reach");
  map.Save(path);
  const ReachMap back = ReachMap::Load(path, map.info().profile_sha256, "arms");
  EXPECT_EQ(back.SortedCells(), map.SortedCells());
  EXPECT_EQ(back.max_count(), map.max_count());
  EXPECT_EQ(back.grid().lower, map.grid().lower);
  EXPECT_EQ(back.grid().upper, map.grid().upper);
  EXPECT_EQ(back.grid().cell_size, map.grid().cell_size);
  EXPECT_EQ(back.grid().orientation_divisions, map.grid().orientation_divisions);
  EXPECT_EQ(back.info().samples, map.info().samples);
  EXPECT_EQ(back.info().accepted, map.info().accepted);
  EXPECT_EQ(back.info().seed, 5u);
  EXPECT_EQ(back.info().frame_b, "R");
  EXPECT_EQ(back.info().software, "test");
  // Saving the loaded map again gives the same bytes.
  back.Save(TempPath("reach_roundtrip2.reach"));
  EXPECT_EQ(ReadFile(path), ReadFile(TempPath("reach_roundtrip2.reach")));
  // The free-xy table is rebuilt on load.
  Rng rng(1);
  for (int i = 0; i < 100; ++i) {
    const Pose X = testing::ToyChainPose(testing::ToyChainRandomQ(rng));
    EXPECT_EQ(back.CountFreeXY(X), map.CountFreeXY(X));
  }
}

TEST(ReachMapIo, RefusesTruncatedFiles) {
  const std::string good = TempPath("reach_good.reach");
  SmallMap().Save(good);
  const std::string bytes = ReadFile(good);
  const std::string path = TempPath("reach_truncated.reach");
  for (size_t keep : {size_t{0}, size_t{10}, size_t{40}, bytes.size() / 2, bytes.size() - 1}) {
    WriteBytes(path, bytes.substr(0, keep));
    ExpectLoadError(path, keep < 16 ? "not a bigrasp reach map" : "truncated");
  }
}

TEST(ReachMapIo, RefusesCorruptedFiles) {
  const std::string good = TempPath("reach_good2.reach");
  SmallMap().Save(good);
  const std::string bytes = ReadFile(good);
  const std::string path = TempPath("reach_corrupt.reach");
  // A flipped bit in the payload and one in the trailer: checksum mismatch.
  for (size_t at : {bytes.size() - 100, bytes.size() - 3}) {
    std::string bad = bytes;
    bad[at] ^= 0x10;
    WriteBytes(path, bad);
    ExpectLoadError(path, "checksum mismatch");
  }
  std::string bad_magic = bytes;
  bad_magic[0] = 'X';
  WriteBytes(path, bad_magic);
  ExpectLoadError(path, "bad magic");
  std::string bad_version = bytes;
  bad_version[8] = 9;
  WriteBytes(path, bad_version);
  ExpectLoadError(path, "format version 9");
  WriteBytes(path, bytes + "extra");
  ExpectLoadError(path, "trailing data");
  ExpectLoadError(TempPath("no_such_file.reach"), "cannot open");
}

TEST(ReachMapIo, RefusesMismatchedRobotOrChain) {
  const std::string path = TempPath("reach_mismatch.reach");
  SmallMap().Save(path);
  ExpectLoadError(path, "built for robot 'toy'", std::string(64, 'b'));
  ExpectLoadError(path, "is a 'arms' map; expected a 'base' map", "", "base");
  EXPECT_NO_THROW(ReachMap::Load(path, std::string(64, 'a'), "arms"));
}

// The payload is decoded in 64 KiB chunks: a map whose payload spans many of them loads whole.
TEST(ReachMapIo, PayloadsLongerThanOneDecodeChunkRoundTrip) {
  ReachGrid grid = testing::ToyGrid();
  grid.cell_size = 0.02;
  grid.orientation_divisions = 8;
  ReachMapInfo info;
  info.chain = "arms";
  ReachBuildOptions opt;
  opt.samples = 400000;
  opt.seed = 3;
  opt.threads = 2;
  const ReachMap map = ReachMap::Build(grid, info, testing::ToyChainSampler(), opt);
  ASSERT_GT(map.num_cells(), 3u * 65536 / 2);  // >= 2 bytes per cell: over 3 chunks
  const std::string path = TempPath("reach_many_chunks.reach");
  map.Save(path);
  EXPECT_EQ(ReachMap::Load(path).SortedCells(), map.SortedCells());
}

// Fuzzer findings (tests/fuzz/fuzz_reach_map.cc): maps whose header was changed and whose checksum
// was then recomputed, in tests/data/fuzz_regressions/reach_map/. Each asked for a huge allocation.
TEST(ReachMapIo, FuzzForgedHeadersAreRefusedBeforeAllocating) {
  const std::string dir = std::string(BIGRASP_SOURCE_DIR) + "/tests/data/fuzz_regressions/reach_map/";
  // payload_raw_bytes 10^11 (the decode buffer was allocated from it), num_cells 10^12 (reserved).
  ExpectLoadError(dir + "raw_bytes_100gb.bgrmap", "corrupted header (52 cells in 99999999999 payload bytes; each cell takes 2 to 15 bytes)");
  ExpectLoadError(dir + "num_cells_1e12.bgrmap", "corrupted header (999999999999 cells in");
  // cell_size 10 um: 200000 x 100000 x 100000 cells (CellsPerPlane and Slice are dense per axis).
  ExpectLoadError(dir + "cell_size_10um.bgrmap", "grid has 200000 cells along x; at most 65536 per axis");
  // cell_size 100 um loads (sparse), but no cut fits in a picture (10^8 cells and more).
  const ReachMap map = ReachMap::Load(dir + "cell_size_100um.bgrmap");
  EXPECT_EQ(map.grid().dims()[0], 20000);
  EXPECT_EQ(map.CellsPerPlane(0).size(), 20000u);
  for (int axis = 0; axis < 3; ++axis) {
    try {
      map.Slice(axis, 0.25);
      ADD_FAILURE() << "expected an error for axis " << axis;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("cells; at most 16777216 are supported"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace bigrasp
