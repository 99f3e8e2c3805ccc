#include "reach/reach_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/hash.h"
#include "reach/toy_chain.h"

namespace bigrasp {
namespace {

using testing::ToyChainPose;
using testing::ToyChainRandomQ;
using testing::ToyChainSampler;
using testing::ToyGrid;

ReachMap BuildToy(uint64_t samples, uint64_t seed, int threads, double reject_above = 10.0) {
  ReachBuildOptions opt;
  opt.samples = samples;
  opt.seed = seed;
  opt.threads = threads;
  ReachMapInfo info;
  info.chain = "toy";
  return ReachMap::Build(ToyGrid(), info, ToyChainSampler(reject_above), opt);
}

TEST(ReachMap, BuildIsDeterministicAcrossThreadCounts) {
  // Not a multiple of the block size, so the short last block is exercised too.
  const uint64_t n = 20 * ReachMap::kBuildBlock + 123;
  const ReachMap one = BuildToy(n, 42, 1);
  const ReachMap two = BuildToy(n, 42, 2);
  EXPECT_GT(one.num_cells(), 1000u);
  EXPECT_EQ(one.SortedCells(), two.SortedCells());
  EXPECT_EQ(one.info().accepted, two.info().accepted);
  const std::string dir = BIGRASP_BINARY_DIR;
  one.Save(dir + "/reach_det_1.reach");
  two.Save(dir + "/reach_det_2.reach");
  EXPECT_EQ(ReadFile(dir + "/reach_det_1.reach"), ReadFile(dir + "/reach_det_2.reach"));

  const ReachMap other_seed = BuildToy(n, 43, 2);
  EXPECT_NE(one.SortedCells(), other_seed.SortedCells());
}

TEST(ReachMap, BucketedCountingGivesTheCellsOfTheHashTablesWithRejectsAndLargeCounts) {
  // The default counting (bucketed keys, sorted and run-length counted, AddPacked) against
  // its plain twin (per-thread CountTables merged), 1 and 2 threads, with rejected samples, a short
  // last block, and a coarse grid so that some cells get counts past 65535 (the compact table's
  // side table).
  ReachGrid coarse = ToyGrid();
  coarse.cell_size = 4.0;  // one or a few position cells
  coarse.orientation_divisions = 1;
  for (const ReachGrid& grid : {ToyGrid(), coarse}) {
    std::vector<std::pair<uint64_t, uint32_t>> reference;
    uint64_t accepted = 0;
    // Bucketed with the early counts of a worker's raw keys after every block or every few
    // (raw_keys_per_worker: 1, 5000; the default 16 Mi is never reached here) and without them.
    for (const size_t raw_keys : {size_t{0}, size_t{1}, size_t{5000}, size_t{16} << 20}) {
      const bool hash = raw_keys == 0;
      for (int threads : {1, 2}) {
        ReachBuildOptions opt;
        opt.samples = 90 * ReachMap::kBuildBlock + 77;
        opt.seed = 5;
        opt.threads = threads;
        opt.hash_tables = hash;
        if (!hash) opt.raw_keys_per_worker = raw_keys;
        const ReachMap map = ReachMap::Build(grid, {}, ToyChainSampler(0.8), opt);
        EXPECT_TRUE(map.compact());
        EXPECT_GT(map.info().rejected, 0u);
        if (reference.empty()) {
          reference = map.SortedCells();
          accepted = map.info().accepted;
          continue;
        }
        EXPECT_EQ(map.SortedCells(), reference) << "raw keys " << raw_keys << " threads " << threads;
        EXPECT_EQ(map.info().accepted, accepted);
      }
    }
    ASSERT_FALSE(reference.empty());
    if (grid.cell_size == coarse.cell_size) {
      EXPECT_GT(std::max_element(reference.begin(), reference.end(),
                                 [](const auto& a, const auto& b) { return a.second < b.second; })->second,
                65535u);
    }
  }
}

TEST(ReachMap, CompactCellsAnswerLikeTheCountTable) {
  // Build and Load give the compact table; the CountTable it replaced is the reference twin.
  ReachMap map = BuildToy(200000, 5, 2);
  ASSERT_TRUE(map.compact());
  const auto cells = map.SortedCells();
  Rng rng(11);
  std::vector<Pose> poses;
  for (int i = 0; i < 3000; ++i) {
    Pose X = Pose::Identity();
    X.translation() = Vec3(rng.Uniform(-0.8, 0.8), rng.Uniform(-0.8, 0.8), rng.Uniform(-0.8, 0.8));
    X.linear() = Quat::UnitRandom().toRotationMatrix();
    poses.push_back(X);
    poses.push_back(ToyChainPose(ToyChainRandomQ(rng)));
  }
  const auto count = map.Counts(poses, false), near = map.Counts(poses, true);
  const ReachSlice slice = map.Slice(2, 0.1, true);
  std::vector<uint32_t> free_xy;
  for (const Pose& X : poses) free_xy.push_back(map.CountFreeXY(X));
  const size_t compact_bytes = map.memory_bytes();
  map.UseCompactCells(false);
  EXPECT_FALSE(map.compact());
  EXPECT_EQ(map.SortedCells(), cells);
  EXPECT_EQ(map.Counts(poses, false), count);
  EXPECT_EQ(map.Counts(poses, true), near);
  EXPECT_EQ(map.Slice(2, 0.1, true).values, slice.values);
  for (size_t i = 0; i < poses.size(); ++i) ASSERT_EQ(map.CountFreeXY(poses[i]), free_xy[i]);
  EXPECT_LT(compact_bytes, map.memory_bytes());
  map.UseCompactCells(true);
  EXPECT_EQ(map.SortedCells(), cells);
  // AddPose after Build works on the thawed table.
  const Pose X = ToyChainPose(ToyChainRandomQ(rng));
  const uint32_t before = map.Count(X);
  ASSERT_TRUE(map.AddPose(X, 3));
  EXPECT_FALSE(map.compact());
  EXPECT_EQ(map.Count(X), before + 3);
}

TEST(ReachMap, PositionBitsMarkExactlyTheReachedPositionsAndCountAgreesWithTheSortedCells) {
  // Also: CountNear and IsReachable with the position bits and orientation groups equal them without.
  // Reference twin of the position filter: the position indices (key / orientation cells) of the
  // sorted cells, and Count as a binary search in them by CellKey.
  ReachMap map = BuildToy(100000, 6, 2);
  const uint64_t n_ori = static_cast<uint64_t>(map.so3().num_cells());
  auto check = [&](const ReachMap& m, uint64_t seed) {
    // The same map without position bits and orientation groups: every probe looks the table up.
    ReachMap unfiltered = m;
    unfiltered.UsePositionBits(false);
    const auto cells = m.SortedCells();
    std::set<uint64_t> positions;
    for (const auto& [key, c] : cells) positions.insert(key / n_ori);
    Rng rng(seed);
    int reached = 0;
    for (int i = 0; i < 20000; ++i) {
      Pose X = i % 2 ? ToyChainPose(ToyChainRandomQ(rng)) : Pose::Identity();
      if (i % 2 == 0) {
        X.translation() = Vec3(rng.Uniform(-0.9, 0.9), rng.Uniform(-0.9, 0.9), rng.Uniform(-0.9, 0.9));
        X.linear() = Quat::UnitRandom().toRotationMatrix();
      }
      const uint64_t key = m.CellKey(X);
      const bool expect = key != ReachMap::kOutside && positions.count(key / n_ori) > 0;
      ASSERT_EQ(m.PositionReached(X.translation()), expect) << X.translation().transpose();
      reached += expect;
      auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(key, uint32_t{0}));
      const uint32_t ref = key != ReachMap::kOutside && it != cells.end() && it->first == key ? it->second : 0;
      ASSERT_EQ(m.Count(X), ref);
      ASSERT_EQ(m.CountNear(X), unfiltered.CountNear(X));
      for (uint32_t need : {1u, 2u, 5u}) {
        ReachQuery q;
        q.min_count = need;
        ASSERT_EQ(m.IsReachable(X, q), unfiltered.IsReachable(X, q)) << need;
      }
    }
    EXPECT_GT(reached, 1000);      // both answers occur
    EXPECT_LT(reached, 19000);
  };
  check(map, 21);
  // A pose at a position nothing reached: the bit follows AddPose (on the thawed table).
  Pose far = Pose::Identity();
  far.translation() = Vec3(0.7, -0.7, 0.7);
  ASSERT_FALSE(map.PositionReached(far.translation()));
  ASSERT_TRUE(map.AddPose(far, 2));
  EXPECT_TRUE(map.PositionReached(far.translation()));
  EXPECT_EQ(map.Count(far), 2u);
  check(map, 22);
  // Load rebuilds the bits from the file's cells.
  const std::string path = std::string(BIGRASP_BINARY_DIR) + "/reach_position_bits.reach";
  map.Save(path);
  check(ReachMap::Load(path), 23);
  // Outside the grid and NaN: not reached.
  EXPECT_FALSE(map.PositionReached(Vec3(5, 0, 0)));
  EXPECT_FALSE(map.PositionReached(Vec3(std::nan(""), 0, 0)));
}

TEST(ReachMap, SampleBookkeepingAddsUp) {
  const ReachMap map = BuildToy(30000, 7, 2, /*reject_above=*/0.0);
  const ReachMapInfo& info = map.info();
  EXPECT_EQ(info.samples, 30000u);
  EXPECT_EQ(info.accepted + info.rejected + info.out_of_bounds, info.samples);
  // q0 uniform in [-2, 2]: half of the samples are rejected (binomial, sd ~ 87).
  EXPECT_NEAR(static_cast<double>(info.rejected), 15000.0, 600.0);
  uint64_t sum = 0;
  for (const auto& [key, count] : map.SortedCells()) sum += count;
  EXPECT_EQ(sum, info.accepted);
  EXPECT_EQ(info.out_of_bounds, 0u);  // the toy chain reaches 0.7 m < 0.75 m
}

TEST(ReachMap, SampledPosesAreFoundAndFarPosesAreNot) {
  const ReachMap map = BuildToy(200000, 1, 2);
  Rng rng(99);
  int found = 0, found_near = 0;
  for (int i = 0; i < 1000; ++i) {
    const Pose X = ToyChainPose(ToyChainRandomQ(rng));
    const uint32_t c = map.Count(X), cn = map.CountNear(X);
    EXPECT_GE(cn, c);
    found += c > 0;
    found_near += cn > 0;
  }
  EXPECT_GT(found, 950);        // recall without tolerance
  EXPECT_GE(found_near, found);
  // The toy chain's tip is at distance >= 0.1 m from A's origin: the centre is unreachable...
  EXPECT_EQ(map.Count(Pose::Identity()), 0u);
  // ...and outside the grid is 0, also with neighbours.
  Pose far = Pose::Identity();
  far.translation() = Vec3(5, 0, 0);
  EXPECT_EQ(map.CellKey(far), ReachMap::kOutside);
  EXPECT_EQ(map.CountNear(far), 0u);
  EXPECT_FALSE(map.IsReachable(far));
}

TEST(ReachMap, NeighbourToleranceReachesAdjacentCells) {
  ReachMap map(ToyGrid(), {});
  Pose X = Pose::Identity();
  X.translation() = Vec3(0.125, 0.025, -0.075);  // a cell centre (grid starts at -0.75, 5 cm cells)
  ASSERT_TRUE(map.AddPose(X, 3));
  EXPECT_EQ(map.Count(X), 3u);
  EXPECT_EQ(map.max_count(), 3u);
  EXPECT_DOUBLE_EQ(map.Value(X), 1.0);

  Pose shifted = X;
  shifted.translation() += Vec3(0.05, -0.05, 0.05);  // diagonal neighbour cell
  EXPECT_EQ(map.Count(shifted), 0u);
  EXPECT_EQ(map.CountNear(shifted), 3u);
  shifted.translation() += Vec3(0.05, 0, 0);  // two cells away
  EXPECT_EQ(map.CountNear(shifted), 0u);

  // Rotate about x by just under one bin: a different orientation cell or the same one, but
  // always within the neighbourhood.
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      Pose rotated = X;
      rotated.rotate(Eigen::AngleAxisd(sign * 0.9 * map.so3().bin_angle(), Vec3::Unit(axis)));
      EXPECT_EQ(map.CountNear(rotated), 3u) << "axis " << axis << " sign " << sign;
    }
  }
  ReachQuery strict;
  strict.neighbours = false;
  EXPECT_FALSE(map.IsReachable(shifted, strict));
  strict.min_count = 4;
  EXPECT_FALSE(map.IsReachable(X, strict));
  strict.min_count = 3;
  EXPECT_TRUE(map.IsReachable(X, strict));
}

TEST(ReachMap, BatchCountsMatchSingleCounts) {
  const ReachMap map = BuildToy(50000, 3, 1);
  Rng rng(4);
  std::vector<Pose> poses;
  for (int i = 0; i < 200; ++i) poses.push_back(ToyChainPose(ToyChainRandomQ(rng)));
  const auto counts = map.Counts(poses);
  const auto near = map.Counts(poses, true);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(counts[i], map.Count(poses[i]));
    EXPECT_EQ(near[i], map.CountNear(poses[i]));
  }
}

TEST(ReachMap, ReachableCandidatesUsesTheRelativePose) {
  ReachMap arms(ToyGrid(), {});
  Rng rng(8);
  const Pose X_LR = ToyChainPose(ToyChainRandomQ(rng));
  arms.AddPose(X_LR);
  Pose X_OL = Pose::Identity();
  X_OL.rotate(Quat(rng.UniformRotation()));
  X_OL.translation() = Vec3(1.0, -2.0, 0.5);
  const Pose X_OR_good = X_OL * X_LR;
  Pose X_OR_bad = X_OR_good;
  X_OR_bad.translation() += Vec3(0.3, 0.3, 0.3);
  const std::vector<Pose> X_OR = {X_OR_bad, X_OR_good, X_OR_bad, X_OR_good};
  EXPECT_EQ(ReachableCandidates(arms, X_OL, X_OR), (std::vector<int>{1, 3}));
  // Using the object frame poses directly (a frame mix-up) would not find them.
  EXPECT_EQ(arms.Count(X_OR_good), 0u);
}

TEST(ReachMap, FreeXYLookupIgnoresPlanarTranslation) {
  ReachMap base(ToyGrid(), {});
  Pose X = Pose::Identity();
  X.rotate(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  X.translation() = Vec3(0.3, 0.2, 0.125);
  base.AddPose(X, 5);
  Pose moved = X;
  moved.translation().x() = -0.6;
  moved.translation().y() = 0.7;
  EXPECT_EQ(base.Count(moved), 0u);
  EXPECT_EQ(base.CountFreeXY(moved), 5u);
  moved.translation().z() = 0.3;
  EXPECT_EQ(base.CountFreeXY(moved), 0u);
  moved.translation().z() = 9.0;
  EXPECT_EQ(base.CountFreeXY(moved), 0u);
}

TEST(ReachMap, SliceMatchesCellCounts) {
  const ReachMap map = BuildToy(50000, 5, 2);
  // Summing the orientation fractions over every z slice counts every stored cell once.
  double total = 0.0;
  const int nz = map.grid().dims()[2];
  uint32_t best = 0;
  for (int iz = 0; iz < nz; ++iz) {
    const double z = map.grid().lower.z() + (iz + 0.5) * map.grid().cell_size;
    total += map.Slice(2, z, true).values.sum() * map.so3().num_cells();
    best = std::max(best, static_cast<uint32_t>(map.Slice(2, z).values.maxCoeff()));
  }
  EXPECT_NEAR(total, static_cast<double>(map.num_cells()), 1e-6);
  const std::vector<uint64_t> planes = map.CellsPerPlane(2);
  ASSERT_EQ(static_cast<int>(planes.size()), nz);
  for (int iz = 0; iz < nz; ++iz) {
    const double z = map.grid().lower.z() + (iz + 0.5) * map.grid().cell_size;
    EXPECT_NEAR(static_cast<double>(planes[iz]), map.Slice(2, z, true).values.sum() * map.so3().num_cells(), 1e-6);
  }
  EXPECT_EQ(best, map.max_count());
  const ReachSlice s = map.Slice(1, 0.0);
  EXPECT_EQ(s.axis_u, 0);
  EXPECT_EQ(s.axis_v, 2);
  EXPECT_EQ(s.values.rows(), map.grid().dims()[0]);
  try {
    map.Slice(2, 3.0);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the grid"), std::string::npos) << e.what();
  }
}

TEST(ReachMap, MergeAddsCounts) {
  const ReachMap a = BuildToy(10000, 1, 1);
  const ReachMap b = BuildToy(10000, 2, 1);
  ReachMap sum = a;
  sum.Merge(b);
  uint64_t total = 0;
  for (const auto& [key, count] : sum.SortedCells()) total += count;
  EXPECT_EQ(total, a.info().accepted + b.info().accepted);
  ReachGrid other = ToyGrid();
  other.cell_size = 0.1;
  ReachMap c(other, {});
  EXPECT_THROW(sum.Merge(c), Error);
}

TEST(ReachMap, RejectsBadGrids) {
  ReachGrid g = ToyGrid();
  g.cell_size = 0.0;
  EXPECT_THROW(ReachMap(g, {}), Error);
  g = ToyGrid();
  g.upper.x() = g.lower.x();
  EXPECT_THROW(ReachMap(g, {}), Error);
  g = ToyGrid();
  g.cell_size = 1e-6;
  EXPECT_THROW(ReachMap(g, {}), Error);  // too many cells
}

}  // namespace
}  // namespace bigrasp
