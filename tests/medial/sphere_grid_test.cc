#include "medial/sphere_grid.h"

#include <gtest/gtest.h>

#include "core/rng.h"

namespace bigrasp {
namespace {

TEST(SphereGrid, WithinMatchesBruteForceOnRandomPoints) {
  std::vector<Vec3> pts;
  Rng rng(11);
  for (int i = 0; i < 2000; ++i) pts.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-0.5, 0.5), rng.Uniform(0, 2));
  for (double cell : {0.05, 0.3, 5.0}) {
    const SphereGrid grid(pts, cell);
    for (int q = 0; q < 50; ++q) {
      const Vec3 p(rng.Uniform(-1.2, 1.2), rng.Uniform(-0.7, 0.7), rng.Uniform(-0.2, 2.2));
      const double r = rng.Uniform(0.0, 0.6);
      std::vector<int> brute;
      for (size_t i = 0; i < pts.size(); ++i) {
        if ((pts[i] - p).norm() <= r) brute.push_back(static_cast<int>(i));
      }
      EXPECT_EQ(grid.Within(p, r), brute) << "cell " << cell;
    }
  }
  EXPECT_TRUE(SphereGrid({}, 0.1).Within(Vec3::Zero(), 1.0).empty());
}

}  // namespace
}  // namespace bigrasp
