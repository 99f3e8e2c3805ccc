#include "reach/so3_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.h"
#include "core/rng.h"

namespace bigrasp {
namespace {

TEST(So3Grid, CellCenterMapsBackToItsCell) {
  for (int n : {1, 2, 5, 8}) {
    So3Grid grid(n);
    ASSERT_EQ(grid.num_cells(), 4 * n * n * n);
    for (int c = 0; c < grid.num_cells(); ++c) {
      const Quat q = grid.CellCenter(c);
      EXPECT_NEAR(q.norm(), 1.0, 1e-12);
      EXPECT_EQ(grid.CellOf(q), c) << "n=" << n << " cell=" << c;
    }
  }
}

TEST(So3Grid, AntipodalQuaternionsShareACell) {
  So3Grid grid(7);
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    Quat q = rng.UniformRotation();
    Quat minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_EQ(grid.CellOf(q), grid.CellOf(minus_q));
    EXPECT_EQ(grid.CellOf(q), grid.CellOf(q.toRotationMatrix()));
    const int c = grid.CellOf(q);
    EXPECT_GE(c, 0);
    EXPECT_LT(c, grid.num_cells());
  }
}

// The unwarped gnomonic cube for comparison: t = q_i / q_m binned directly.
int GnomonicCell(const Quat& q, int n) {
  const double a[4] = {q.w(), q.x(), q.y(), q.z()};
  int m = 0;
  for (int i = 1; i < 4; ++i)
    if (std::abs(a[i]) > std::abs(a[m])) m = i;
  int cell = m;
  for (int i = 0; i < 4; ++i) {
    if (i == m) continue;
    const double t = a[i] / a[m];  // sign-normalised: q and -q give the same t
    cell = cell * n + std::clamp(static_cast<int>(std::floor((t + 1.0) * 0.5 * n)), 0, n - 1);
  }
  return cell;
}

double VolumeRatio(const std::vector<int>& counts) {
  const auto [mn, mx] = std::minmax_element(counts.begin(), counts.end());
  return *mn > 0 ? static_cast<double>(*mx) / *mn : 1e9;
}

// The grid is close to uniform: Monte Carlo estimate of the cell volumes (fraction of uniformly
// random rotations per cell). With 1.5 million samples over 256 cells (~5900 per cell) the
// relative noise of one cell's count is ~1.3%, so the measured max/min ratio is accurate to a few
// per cent. The arctan warping must beat the unwarped gnomonic cube by a wide margin.
TEST(So3Grid, CellVolumesAreNearlyUniform) {
  constexpr int kDivisions = 4;
  constexpr int kSamples = 1500000;
  constexpr double kMaxVolumeRatio = 1.8;  // measured 1.69 (n = 4)
  So3Grid grid(kDivisions);
  std::vector<int> counts(grid.num_cells(), 0), gnomonic(grid.num_cells(), 0);
  Rng rng(11);
  for (int i = 0; i < kSamples; ++i) {
    const Quat q = rng.UniformRotation();
    ++counts[grid.CellOf(q)];
    ++gnomonic[GnomonicCell(q, kDivisions)];
  }
  const double ratio = VolumeRatio(counts), ratio_gnomonic = VolumeRatio(gnomonic);
  std::printf("SO3Grid n=%d: max/min cell volume ratio %.3f (unwarped cube: %.3f)\n", kDivisions,
              ratio, ratio_gnomonic);
  EXPECT_LT(ratio, kMaxVolumeRatio);
  EXPECT_LT(ratio * 1.5, ratio_gnomonic);
}

// Every rotation is within a bounded angle of its cell centre, and the bound shrinks like 1/n.
TEST(So3Grid, RotationsAreCloseToTheirCellCentre) {
  for (int n : {4, 8, 12}) {
    So3Grid grid(n);
    Rng rng(5);
    double worst = 0.0;
    for (int i = 0; i < 100000; ++i) {
      const Quat q = rng.UniformRotation();
      worst = std::max(worst, q.angularDistance(grid.CellCenter(grid.CellOf(q))));
    }
    // A cell is at most one bin (pi / n of rotation angle) wide along each of 3 axes; its
    // centre is within half the diagonal, sqrt(3)/2 * pi/n (plus warping slack).
    EXPECT_LT(worst, 1.1 * std::sqrt(3.0) / 2.0 * grid.bin_angle()) << "n=" << n;
  }
}

TEST(So3Grid, RejectsBadDivisions) {
  EXPECT_THROW(So3Grid(0), Error);
  EXPECT_THROW(So3Grid(300), Error);
}

}  // namespace
}  // namespace bigrasp
