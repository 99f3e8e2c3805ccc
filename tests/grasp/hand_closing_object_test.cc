// ClosingObject's feature-point grid (hand_closing_object.cc) against a brute-force scan: the fast
// closing sweeps only the features ForFeaturesNear reports, so a feature it missed could let a
// sharp object edge slip between a link's samples (docs/kinematics.md, "FK implementations and
// grids: which is the reference").
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "core/rng.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "grasp/hand_closing.h"

namespace bigrasp {
namespace {

// Every feature point inside a box is reported, none twice, for boxes anywhere around the object
// (inside, across its bounds, beyond them) and of any size up to most of the object.
void ExpectFeaturesNearIsASupersetOfTheScan(const TriangleMesh& mesh, uint64_t seed) {
  const ClosingObject object(mesh);
  const std::vector<Vec3>& fp = object.feature_points();
  ASSERT_FALSE(fp.empty());
  const Eigen::AlignedBox3d bounds = object.bounds();
  const Vec3 size = bounds.sizes();
  std::vector<int> seen(fp.size(), 0);
  long reported = 0, inside = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Rng rng = Rng::ForStream(seed, trial);
    Vec3 centre, half;
    for (int k = 0; k < 3; ++k) {
      centre[k] = rng.Uniform(bounds.min()[k] - 0.2 * size[k], bounds.max()[k] + 0.2 * size[k]);
      half[k] = trial % 10 == 0 ? 0.0 : rng.Uniform(0.0, 0.3 * size[k]);  // some degenerate boxes
    }
    const Eigen::AlignedBox3d box(centre - half, centre + half);
    std::fill(seen.begin(), seen.end(), 0);
    object.ForFeaturesNear(box, [&](int i) {
      ASSERT_GE(i, 0);
      ASSERT_LT(i, static_cast<int>(fp.size()));
      ++seen[i];
      ++reported;
    });
    for (size_t i = 0; i < fp.size(); ++i) {
      EXPECT_LE(seen[i], 1) << "feature " << i << " reported twice, trial " << trial;
      if (!box.contains(fp[i])) continue;
      ++inside;
      EXPECT_EQ(seen[i], 1) << "feature " << i << " inside the box not reported, trial " << trial;
    }
  }
  // The grid prunes: far fewer reports than features x boxes (a scan), at least the true ones.
  EXPECT_GE(reported, inside);
  EXPECT_LT(reported, 2000L * static_cast<long>(fp.size()) / 2);
}

TEST(ClosingObjectTest, FeaturesNearMatchesBruteForceOnBox) {
  ExpectFeaturesNearIsASupersetOfTheScan(MakeBox(Vec3(0.06, 0.1, 0.16)), 1);
}

TEST(ClosingObjectTest, FeaturesNearMatchesBruteForceOnRevolution) {
  const std::vector<Eigen::Vector2d> profile = {{0.0, 0.0},   {0.045, 0.0}, {0.06, 0.04}, {0.062, 0.08}, {0.05, 0.13},
                                                {0.032, 0.17}, {0.03, 0.2}, {0.04, 0.24}, {0.0, 0.24}};
  ExpectFeaturesNearIsASupersetOfTheScan(MakeRevolution(profile, 48), 2);
}

TEST(ClosingObjectTest, FeaturesNearMatchesBruteForceOnYcbCrackerBox) {
  const std::string path = std::string(BIGRASP_SHARED_DATA) + "/objects/ycb_003_cracker_box.obj";
  if (!std::ifstream(path)) GTEST_SKIP() << "missing " << path;
  ExpectFeaturesNearIsASupersetOfTheScan(LoadMesh(path), 3);
}

}  // namespace
}  // namespace bigrasp
