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

// CellOf with the bins found by a linear scan over the same edges (the reference for the
// branch-free binary search), including t exactly on an edge and at +-1.
int LinearScanCell(const Quat& q, int n) {
  const double a[4] = {q.w(), q.x(), q.y(), q.z()};
  int m = 0;
  double best = std::abs(a[0]);
  for (int i = 1; i < 4; ++i) {
    if (std::abs(a[i]) > best) {
      best = std::abs(a[i]);
      m = i;
    }
  }
  const double inv = (a[m] > 0.0 ? 1.0 : -1.0) / best;
  int cell = m;
  for (int i = 0; i < 4; ++i) {
    if (i == m) continue;
    const double t = a[i] * inv;
    int b = 0;
    while (b < n - 1 && !(t < std::tan((-1.0 + 2.0 * (b + 1) / n) * M_PI / 4.0))) ++b;
    cell = cell * n + b;
  }
  return cell;
}

TEST(So3Grid, BinarySearchOfBinsMatchesALinearScan) {
  Rng rng(17);
  for (int n : {1, 2, 3, 7, 8, 12, 33, 256}) {
    const So3Grid grid(n);
    for (int i = 0; i < 20000; ++i) {
      const Quat q = rng.UniformRotation();
      ASSERT_EQ(grid.CellOf(q), LinearScanCell(q, n)) << "n=" << n;
    }
    // Components exactly on bin edges (t = edge value) and on the cube's edges (t = +-1).
    for (int b = 0; b + 1 < n; ++b) {
      const double edge = std::tan((-1.0 + 2.0 * (b + 1) / n) * M_PI / 4.0);
      for (const double t : {edge, -edge, 1.0, -1.0, 0.0}) {
        const Quat q(1.0, t, 0.5 * t, -t);  // not normalised: CellOf only uses ratios
        ASSERT_EQ(grid.CellOf(q), LinearScanCell(q, n)) << "n=" << n << " t=" << t;
      }
    }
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

double VolumeRatio(const std::vector<double>& v) {
  const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
  return *mn > 0 ? *mx / *mn : 1e9;
}

// Exact cell volumes of one cube face, from the construction's density.
//
// Chart of the face m = w (the other three are congruent: a signed permutation of the quaternion
// components is an isometry of S^3 that maps face onto face and cell onto cell): q = (1, t) / |(1, t)|
// with t = (q_x, q_y, q_z) / q_w in [-1, 1]^3. The central (gnomonic) projection of S^n onto its
// tangent plane at distance 1 has volume element (1 + |t|^2)^(-(n+1)/2) dt, so on S^3
//   dV = (1 + |t|^2)^-2 d^3t.                                                        (1)
// (Check: over all of R^3 it integrates to 4 pi * pi/4 = pi^2, half of |S^3| = 2 pi^2, because q and -q
// are one point of the chart; the test below checks pi^2 / 4 per face.) The grid bins
// u_i = atan(t_i) / (pi/4) in n equal intervals, dt_i = (pi/4) (1 + t_i^2) du_i, so in u
//   dV = rho(u) d^3u,  rho(u) = (pi/4)^3 prod_i (1 + t_i^2) / (1 + sum_i t_i^2)^2.      (2)
// The unwarped gnomonic cube (GnomonicCell) bins t itself, with density (1).
// Haar measure on SO(3) is the uniform measure on S^3 / {q, -q}, so the fraction of uniformly random
// rotations in a cell is its volume / pi^2.
//
// Bound on the volume ratio. Every cell is a u-cube of the same side 2/n, so any two cells' volumes
// differ at most by the ratio max rho / min rho over the face. With s_i = t_i^2 in [0, 1],
// rho / (pi/4)^3 = f(s) = prod (1 + s_i) / (1 + S)^2, S = sum s_i:
//  * f <= 1 = f(0): (1 + S)^2 - prod (1 + s_i) = S + sum s_i^2 + sum_{i<j} s_i s_j - s_1 s_2 s_3 >= 0
//    because S >= s_1 >= s_1 s_2 s_3.
//  * In one variable x = s_1 (the others fixed), f = A (1 + x) / (B + x)^2 with B = 1 + s_2 + s_3,
//    whose derivative has the sign of B - 2 - x: f rises, then falls, so its minimum on [0, 1] is at an
//    end. Hence the minimum over the cube is at a vertex: f(0,0,0) = 1, f(1,0,0) = 1/2,
//    f(1,1,0) = 4/9, f(1,1,1) = 1/2; min f = 4/9.
// So every two cells' volumes are within 9/4, for every n. For the unwarped cube, density (1) on
// equal t-cubes runs from 1 (t = 0) to 1/16 (t = (1, 1, 1)): ratio at most 16.
constexpr double kWarpedRatioBound = 9.0 / 4.0;
constexpr double kGnomonicRatioBound = 16.0;

// Volumes of the n^3 cells of face 0 (index (b1 n + b2) n + b3, as CellOf numbers them) by a
// product Gauss-Legendre rule, 8 nodes per axis and cell: the densities are analytic on each cell
// (tan is smooth on [-pi/4, pi/4]), so the rule's error is far below the Monte Carlo noise; the face
// total is checked against pi^2 / 4.
std::vector<double> ExactFaceVolumes(int n, bool warped) {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                              -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                              0.7966664774136267,  0.9602898564975363};
  static const double w[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                              0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                              0.2223810344533745, 0.1012285362903763};
  const double h = 1.0 / n;  // half-width of a bin in u (warped) or t (unwarped)
  std::vector<double> v(n * n * n, 0.0);
  for (int b1 = 0; b1 < n; ++b1)
    for (int b2 = 0; b2 < n; ++b2)
      for (int b3 = 0; b3 < n; ++b3) {
        const int b[3] = {b1, b2, b3};
        double sum = 0.0;
        for (int i = 0; i < 8; ++i)
          for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 8; ++k) {
              const int node[3] = {i, j, k};
              double jac = 1.0, t2 = 0.0;
              for (int a = 0; a < 3; ++a) {
                const double c = -1.0 + (2 * b[a] + 1) * h + h * x[node[a]];
                const double t = warped ? std::tan(c * M_PI / 4.0) : c;
                if (warped) jac *= M_PI / 4.0 * (1.0 + t * t);
                t2 += t * t;
              }
              sum += w[i] * w[j] * w[k] * jac / ((1.0 + t2) * (1.0 + t2));
            }
        v[(b1 * n + b2) * n + b3] = sum * h * h * h;
      }
  return v;
}

// The grid is close to uniform. The exact cell volumes (ExactFaceVolumes) must respect the derived
// bounds (9/4 warped, 16 unwarped), the warping must make the grid more uniform than the unwarped
// cube, and CellOf must realise those volumes: the number of uniformly random rotations in each cell
// lies within kSigmas binomial standard deviations of N * volume / pi^2. kSigmas = 5: the chance that
// any of the 2 x 256 counts of a correct grid falls outside is below 512 * 5.7e-7 = 3e-4 (and the seed
// is fixed), while a binning that moves more than 5 sigma / sqrt(N p) = 6.5 % of a cell's volume
// (N p ~ 5900 samples per cell) into or out of it fails.
TEST(So3Grid, CellVolumesAreNearlyUniform) {
  constexpr int kDivisions = 4;
  constexpr int kSamples = 1500000;
  constexpr double kSigmas = 5.0;
  const int per_face = kDivisions * kDivisions * kDivisions;
  const std::vector<double> exact = ExactFaceVolumes(kDivisions, true);
  const std::vector<double> exact_gnomonic = ExactFaceVolumes(kDivisions, false);
  double total = 0.0, total_gnomonic = 0.0;
  for (int c = 0; c < per_face; ++c) total += exact[c], total_gnomonic += exact_gnomonic[c];
  EXPECT_NEAR(total, M_PI * M_PI / 4.0, 1e-9);
  EXPECT_NEAR(total_gnomonic, M_PI * M_PI / 4.0, 1e-9);
  const double ratio_exact = VolumeRatio(exact), ratio_exact_gnomonic = VolumeRatio(exact_gnomonic);
  EXPECT_LE(ratio_exact, kWarpedRatioBound);
  EXPECT_LE(ratio_exact_gnomonic, kGnomonicRatioBound);
  EXPECT_LT(ratio_exact, ratio_exact_gnomonic);

  So3Grid grid(kDivisions);
  ASSERT_EQ(grid.num_cells(), 4 * per_face);
  std::vector<double> counts(grid.num_cells(), 0.0), gnomonic(grid.num_cells(), 0.0);
  Rng rng(11);
  for (int i = 0; i < kSamples; ++i) {
    const Quat q = rng.UniformRotation();
    ++counts[grid.CellOf(q)];
    ++gnomonic[GnomonicCell(q, kDivisions)];
  }
  for (int c = 0; c < grid.num_cells(); ++c) {
    for (const bool warped : {true, false}) {
      const double p = (warped ? exact : exact_gnomonic)[c % per_face] / (M_PI * M_PI);
      const double expected = kSamples * p, sigma = std::sqrt(kSamples * p * (1.0 - p));
      EXPECT_NEAR((warped ? counts : gnomonic)[c], expected, kSigmas * sigma)
          << (warped ? "warped" : "unwarped") << " cell " << c;
    }
  }
  std::printf("SO3Grid n=%d: max/min cell volume ratio %.3f measured, %.3f exact, bound %.3f (unwarped "
              "cube: %.3f measured, %.3f exact, bound %.0f)\n",
              kDivisions, VolumeRatio(counts), ratio_exact, kWarpedRatioBound, VolumeRatio(gnomonic),
              ratio_exact_gnomonic, kGnomonicRatioBound);
}

// The density bound holds for every n (checked on the exact volumes, no sampling). Doubling n splits
// every cell into 8, so the largest child holds at least 1/8 of the largest parent and the smallest
// child at most 1/8 of the smallest parent: the ratio cannot decrease along n = 1, 2, 4, ...
TEST(So3Grid, ExactCellVolumeRatioIsBelowTheDerivedBound) {
  double previous = 1.0;
  for (int n : {1, 2, 4, 8, 16}) {
    const double ratio = VolumeRatio(ExactFaceVolumes(n, true));
    EXPECT_LE(ratio, kWarpedRatioBound) << "n=" << n;
    EXPECT_GE(ratio, previous - 1e-12) << "n=" << n;
    previous = ratio;
  }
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
