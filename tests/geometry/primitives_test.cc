#include "geometry/primitives.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <map>
#include <utility>

#include "core/error.h"

namespace bigrasp {
namespace {

// Every directed edge appears once and its reverse once: closed, consistently oriented, manifold.
void ExpectWatertight(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : directed) {
    EXPECT_EQ(n, 1) << m.source << " edge " << e.first << "-" << e.second;
    EXPECT_EQ(directed.count({e.second, e.first}), 1u) << m.source << " open edge";
  }
  for (size_t i = 0; i < m.triangles.size(); ++i) EXPECT_GT(m.FaceNormalScaled(i).norm(), 0.0) << m.source;
}

TEST(Primitives, BoxVolumeAndOrientation) {
  const auto m = MakeBox(Vec3(0.1, 0.2, 0.3));
  ExpectWatertight(m);
  EXPECT_NEAR(SignedVolume(m), 0.1 * 0.2 * 0.3, 1e-12);
  // Outward: each face normal points away from the centre.
  for (size_t i = 0; i < m.NumTriangles(); ++i) EXPECT_GT(m.FaceNormalScaled(i).dot(m.Corner(i, 0)), 0.0);
}

TEST(Primitives, CylinderIsCentredOnZ) {
  const int n = 256;
  const auto m = MakeCylinder(0.05, 0.4, n);
  ExpectWatertight(m);
  const double polygon_area = 0.5 * n * 0.05 * 0.05 * std::sin(2 * M_PI / n);
  EXPECT_NEAR(SignedVolume(m), polygon_area * 0.4, 1e-12);
  EXPECT_NEAR(m.Bounds().min().z(), -0.2, 1e-12);
  EXPECT_NEAR(m.Bounds().max().z(), 0.2, 1e-12);
}

TEST(Primitives, SphereConvergesToBall) {
  const auto m = MakeSphere(0.1, 4);
  ExpectWatertight(m);
  EXPECT_EQ(m.NumTriangles(), 20u * 256u);
  for (const auto& v : m.vertices) EXPECT_NEAR(v.norm(), 0.1, 1e-12);
  EXPECT_NEAR(SignedVolume(m), 4.0 / 3.0 * M_PI * 1e-3, 0.01 * 4.0 / 3.0 * M_PI * 1e-3);
}

TEST(Primitives, CapsuleAndTorusVolumes) {
  const auto c = MakeCapsule(0.05, 0.2, 128, 32);
  ExpectWatertight(c);
  const double vc = M_PI * 0.05 * 0.05 * 0.2 + 4.0 / 3.0 * M_PI * std::pow(0.05, 3);
  EXPECT_NEAR(SignedVolume(c), vc, 0.01 * vc);
  EXPECT_NEAR(c.Bounds().max().z(), 0.15, 1e-12);
  const auto t = MakeTorus(0.3, 0.05, 128, 64);
  ExpectWatertight(t);
  const double vt = 2 * M_PI * M_PI * 0.3 * 0.05 * 0.05;
  EXPECT_NEAR(SignedVolume(t), vt, 0.01 * vt);
  ExpectWatertight(MakeCapsule(0.05, 0.0, 16, 4));
}

TEST(Primitives, RevolutionEitherDirectionIsOutward) {
  std::vector<Eigen::Vector2d> profile = {{0.0, 0.0}, {0.1, 0.0}, {0.12, 0.2}, {0.05, 0.3}, {0.0, 0.3}};
  const auto a = MakeRevolution(profile, 32);
  std::reverse(profile.begin(), profile.end());
  const auto b = MakeRevolution(profile, 32);
  ExpectWatertight(a);
  ExpectWatertight(b);
  EXPECT_GT(SignedVolume(a), 0.0);
  EXPECT_NEAR(SignedVolume(a), SignedVolume(b), 1e-12);
  ExpectWatertight(MakeTube(Vec3(0, 0, 0), Vec3(1, 1, 0), 0.02, 12));
}

TEST(Primitives, BadArgumentsThrow) {
  EXPECT_THROW(MakeBox(Vec3(0, 1, 1)), Error);
  EXPECT_THROW(MakeCylinder(-1, 1), Error);
  EXPECT_THROW(MakeTorus(0.1, 0.2), Error);
  EXPECT_THROW(MakeRevolution({{0.1, 0.0}}), Error);
}

}  // namespace
}  // namespace bigrasp
