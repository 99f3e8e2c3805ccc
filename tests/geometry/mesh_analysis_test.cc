#include "geometry/mesh_analysis.h"

#include <gtest/gtest.h>

#include "geometry/primitives.h"

namespace bigrasp {
namespace {

TEST(MeshAnalysis, PartsAndVolumeOfTwoBoxes) {
  TriangleMesh m = MakeBox(Vec3(1, 1, 1));
  Pose X = Pose::Identity();
  X.translation() = Vec3(3, 0, 0);
  m.Append(MakeSphere(0.5, 3), X);
  const MeshReport r = AnalyzeMesh(m);
  EXPECT_EQ(r.parts, 2);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.outward);
  EXPECT_NEAR(r.volume, 1.0 + 4.0 / 3.0 * M_PI * 0.125, 0.02);
  EXPECT_NEAR(r.area, 6.0 + 4 * M_PI * 0.25, 0.05);
}

TEST(MeshAnalysis, OpenNonManifoldAndFlippedEdges) {
  TriangleMesh open = MakeBox(Vec3(1, 1, 1));
  open.triangles.pop_back();
  const MeshReport ro = AnalyzeMesh(open);
  EXPECT_EQ(ro.open_edges, 3);
  EXPECT_FALSE(ro.closed);

  TriangleMesh flipped = MakeBox(Vec3(1, 1, 1));
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_EQ(AnalyzeMesh(flipped).inconsistent_edges, 3);  // all three edges of the flipped triangle
  // Three triangles on one edge.
  TriangleMesh fan;
  fan.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1)};
  fan.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_EQ(AnalyzeMesh(fan).non_manifold_edges, 1);
}

}  // namespace
}  // namespace bigrasp
