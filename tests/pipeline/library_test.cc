#include "pipeline/library.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "core/error.h"

namespace bigrasp::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("bigrasp_library_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A library of n files of different sizes (the expected cost).
std::vector<LibraryEntry> MakeLibrary(const fs::path& dir, int n) {
  std::vector<LibraryEntry> lib;
  for (int i = 0; i < n; ++i) {
    const fs::path p = dir / ("o" + std::to_string(i) + ".obj");
    std::ofstream(p) << std::string(static_cast<size_t>(100 + (i * 7919) % 1000), '#');
    lib.push_back({p.string(), "o" + std::to_string(i), 1.0});
  }
  return lib;
}

TEST(Library, ShardsPartitionTheLibraryAndBalanceTheCost) {
  const auto lib = MakeLibrary(TempDir("shards"), 37);
  for (int n : {1, 2, 3, 5, 37, 40}) {
    std::map<std::string, int> count;
    uint64_t lo = UINT64_MAX, hi = 0, biggest = 0;
    for (const auto& e : lib) biggest = std::max(biggest, ExpectedCost(e));
    for (int k = 1; k <= n; ++k) {
      uint64_t cost = 0;
      const auto part = ShardOf(lib, Shard{k, n});
      for (const auto& e : part) {
        ++count[e.name];
        cost += ExpectedCost(e);
      }
      lo = std::min(lo, cost);
      hi = std::max(hi, cost);
      // Library order within a shard.
      for (size_t i = 1; i < part.size(); ++i) {
        EXPECT_LT(std::stoi(part[i - 1].name.substr(1)), std::stoi(part[i].name.substr(1)));
      }
    }
    EXPECT_EQ(count.size(), lib.size()) << n << " shards";
    for (const auto& [name, c] : count) EXPECT_EQ(c, 1) << name << " in " << c << " of " << n << " shards";
    // Greedy LPT: no shard exceeds another by more than the largest object.
    if (n <= static_cast<int>(lib.size())) {
      EXPECT_LE(hi - lo, biggest) << n << " shards";
    }
  }
}

// Cost balancing, not count balancing (issue 26: the meshes above differ by at most 1 KB against the
// 1 MiB per object, so any split with equal counts passed): two 10 MiB meshes (cost 11 MiB) and ten
// empty ones (1 MiB) in library order; a split by count or by position puts both large ones in one
// shard (22 + 5 against 5 MiB), the cost-balancing split puts one in each and evens out the rest.
TEST(Library, ShardsBalanceCostsThatDifferTenfold) {
  const fs::path dir = TempDir("tenfold");
  std::vector<LibraryEntry> lib;
  for (int i = 0; i < 12; ++i) {
    const fs::path p = dir / ("m" + std::to_string(i) + ".obj");
    std::ofstream(p).close();
    if (i == 0 || i == 2) fs::resize_file(p, uintmax_t{10} << 20);  // sparse: cost without the disk
    lib.push_back({p.string(), "m" + std::to_string(i), 1.0});
  }
  EXPECT_GE(ExpectedCost(lib[0]), 10 * ExpectedCost(lib[1]));
  uint64_t cost[2] = {0, 0};
  int large[2] = {0, 0};
  for (int k = 1; k <= 2; ++k) {
    for (const LibraryEntry& e : ShardOf(lib, Shard{k, 2})) {
      cost[k - 1] += ExpectedCost(e);
      large[k - 1] += e.name == "m0" || e.name == "m2";
    }
  }
  EXPECT_EQ(large[0], 1);
  EXPECT_EQ(large[1], 1);
  EXPECT_EQ(cost[0], cost[1]);  // 11 + 5 x 1 MiB each
  // The MPI queue hands the large ones out first.
  const auto order = CostOrder(lib);
  EXPECT_EQ(order[0], 0u);
  EXPECT_EQ(order[1], 2u);
}

TEST(Library, CostOrderIsLargestFirst) {
  const auto lib = MakeLibrary(TempDir("cost"), 12);
  const auto order = CostOrder(lib);
  ASSERT_EQ(order.size(), lib.size());
  for (size_t i = 1; i < order.size(); ++i) EXPECT_GE(ExpectedCost(lib[order[i - 1]]), ExpectedCost(lib[order[i]]));
}

TEST(Library, ShardSpecIsChecked) {
  EXPECT_EQ(Shard::Parse("2/8").k, 2);
  EXPECT_EQ(Shard::Parse("2/8").n, 8);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/3", "1/3/4", ""}) {
    try {
      Shard::Parse(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--shard"), std::string::npos) << e.what();
    }
  }
}

TEST(Library, ManifestWithTwoEqualNamesIsRefused) {
  const fs::path d = TempDir("names");
  std::ofstream(d / "a.obj") << "#";
  std::ofstream(d / "lib.json") << R"([{"path": "a.obj", "name": "x"}, {"path": "a.obj", "name": "x", "scale": 2}])";
  try {
    ListLibrary((d / "lib.json").string(), 1.0);
    FAIL() << "accepted two objects named x";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("two objects are named 'x'"), std::string::npos) << e.what();
  }
  std::ofstream(d / "bad.json") << R"([{"path": "a.obj", "scale": "big"}])";
  EXPECT_THROW(ListLibrary((d / "bad.json").string(), 1.0), Error);
}

}  // namespace
}  // namespace bigrasp::pipeline
