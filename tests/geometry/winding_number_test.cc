#include "geometry/winding_number.h"

#include <gtest/gtest.h>

#include "core/rng.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

// Error of the fast evaluation relative to the exact sum, for beta = 2.
// First-order (dipole) far field: about 3% worst case near the surface, far below the 0.5 threshold.
constexpr double kFastTolerance = 0.05;

TEST(WindingNumber, InsideOneOutsideZeroOnClosedMesh) {
  const TriangleMesh m = MakeTorus(0.3, 0.1, 64, 24);
  const WindingNumber w(m);
  EXPECT_NEAR(w.EvaluateExact(Vec3(0.3, 0, 0)), 1.0, 1e-9);
  EXPECT_NEAR(w.EvaluateExact(Vec3(0, 0, 0)), 0.0, 1e-9);  // the hole of the torus
  EXPECT_NEAR(w.EvaluateExact(Vec3(2, 1, 0)), 0.0, 1e-9);
}

TEST(WindingNumber, FastMatchesExactOnRandomPoints) {
  TriangleMesh m = MakeSphere(0.2, 4);
  m.Append(MakeBox(Vec3(0.3, 0.1, 0.1)));  // overlapping part: winding 2 in the overlap
  const WindingNumber w(m);
  for (int i = 0; i < 300; ++i) {
    Rng rng = Rng::ForStream(7, i);
    const Vec3 p(rng.Uniform(-0.4, 0.4), rng.Uniform(-0.4, 0.4), rng.Uniform(-0.4, 0.4));
    EXPECT_NEAR(w.Evaluate(p), w.EvaluateExact(p), kFastTolerance) << p.transpose();
  }
  EXPECT_NEAR(w.Evaluate(Vec3(0, 0, 0)), 2.0, kFastTolerance);
  EXPECT_NEAR(w.Evaluate(Vec3(0.12, 0.12, 0.0)), 1.0, kFastTolerance);
}

TEST(WindingNumber, OpenCupIsInsideBelowTheRim) {
  // A closed revolution with its top cap removed: an open-rimmed vessel like vase_aws.dae.
  TriangleMesh cup = MakeRevolution({{0.0, 0.0}, {0.1, 0.0}, {0.1, 0.3}, {0.0, 0.3}}, 48);
  std::vector<Eigen::Vector3i> kept;
  for (size_t i = 0; i < cup.NumTriangles(); ++i) {
    const bool top = cup.Corner(i, 0).z() > 0.29 && cup.Corner(i, 1).z() > 0.29 && cup.Corner(i, 2).z() > 0.29;
    if (!top) kept.push_back(cup.triangles[i]);
  }
  cup.triangles = kept;
  const WindingNumber w(cup);
  EXPECT_GT(w.Evaluate(Vec3(0, 0, 0.1)), 0.5);
  EXPECT_LT(w.Evaluate(Vec3(0, 0, 0.5)), 0.5);
  EXPECT_LT(w.Evaluate(Vec3(0.2, 0, 0.1)), 0.5);
}

}  // namespace
}  // namespace bigrasp
