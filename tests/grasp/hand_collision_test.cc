#include "grasp/hand_collision.h"

#include <gtest/gtest.h>

#include "core/rng.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

// Two axis-aligned boxes: their surfaces cross iff the boxes overlap and neither contains the other.
TEST(MeshColliderTest, BoxesAgreeWithAnalyticOverlap) {
  const Vec3 size_a(0.1, 0.06, 0.04);
  const MeshCollider collider(MakeBox(size_a));
  Rng rng(3);
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 size_b(rng.Uniform(0.01, 0.05), rng.Uniform(0.01, 0.05), rng.Uniform(0.01, 0.05));
    const Vec3 c(rng.Uniform(-0.1, 0.1), rng.Uniform(-0.07, 0.07), rng.Uniform(-0.05, 0.05));
    const Eigen::AlignedBox3d a(-size_a / 2, size_a / 2), b(c - size_b / 2, c + size_b / 2);
    const bool overlap = a.intersects(b);
    const bool contained = a.contains(b) || b.contains(a);
    // Skip near-tangent cases where float round-off decides.
    const Eigen::AlignedBox3d inter = a.intersection(b);
    if (overlap && inter.sizes().minCoeff() < 1e-6) continue;
    Pose X_OF = Pose::Identity();
    X_OF.translation() = c;
    const bool expect = overlap && !contained;
    EXPECT_EQ(collider.Intersects(MakeBox(size_b), X_OF), expect) << "trial " << trial;
    (expect ? hits : misses)++;
    std::vector<Vec3> pts;
    std::vector<int> tris;
    const int n = collider.CrossingPoints(MakeBox(size_b), X_OF, &pts, &tris);
    EXPECT_EQ(n > 0, expect);
    for (const Vec3& p : pts) {
      // Crossing points lie on both surfaces.
      const Vec3 da = (p.cwiseAbs() - size_a / 2);
      EXPECT_NEAR(da.maxCoeff(), 0.0, 1e-12);
      const Vec3 db = ((p - c).cwiseAbs() - size_b / 2);
      EXPECT_NEAR(db.maxCoeff(), 0.0, 1e-12);
    }
  }
  EXPECT_GT(hits, 50);
  EXPECT_GT(misses, 50);
}

// Sphere vs sphere: the meshes cross iff the centre distance lies between |ra - rb| and ra + rb
// (up to the tessellation error of the icospheres).
TEST(MeshColliderTest, SpheresAgreeWithDistance) {
  const double ra = 0.05, rb = 0.02;
  const MeshCollider collider(MakeSphere(ra, 3));
  const TriangleMesh b = MakeSphere(rb, 3);
  const double tess = ra * 0.005 + rb * 0.005;  // icosphere subdiv 3: faces within 0.5 % of r
  Rng rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 c = rng.UnitVector() * rng.Uniform(0.0, 0.09);
    const double d = c.norm();
    if (std::abs(d - (ra + rb)) < tess || std::abs(d - (ra - rb)) < tess) continue;
    Pose X_OF = Pose::Identity();
    X_OF.translation() = c;
    EXPECT_EQ(collider.Intersects(b, X_OF), d < ra + rb && d > ra - rb) << d;
  }
}

TEST(MeshColliderTest, TriangleEdgeCases) {
  const Vec3 p0(0, 0, 0), p1(1, 0, 0), p2(0, 1, 0);
  double s = -1;
  EXPECT_TRUE(SegmentCrossesTriangle(Vec3(0.2, 0.2, -1), Vec3(0.2, 0.2, 1), p0, p1, p2, &s));
  EXPECT_DOUBLE_EQ(s, 0.5);
  EXPECT_FALSE(SegmentCrossesTriangle(Vec3(0.2, 0.2, 0.1), Vec3(0.2, 0.2, 1), p0, p1, p2, &s));
  EXPECT_FALSE(SegmentCrossesTriangle(Vec3(0.8, 0.8, -1), Vec3(0.8, 0.8, 1), p0, p1, p2, &s));
  // Parallel segment in the plane: not a crossing.
  EXPECT_FALSE(SegmentCrossesTriangle(Vec3(-1, 0.2, 0), Vec3(2, 0.2, 0), p0, p1, p2, &s));
  // Piercing triangles.
  EXPECT_TRUE(TrianglesIntersect(p0, p1, p2, Vec3(0.2, 0.2, -1), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.4, 1)));
  EXPECT_FALSE(TrianglesIntersect(p0, p1, p2, Vec3(0.2, 0.2, 0.1), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.4, 1)));
}

// The BVH's first segment hit equals a brute-force scan over all triangles (smallest crossing).
TEST(MeshColliderTest, FirstSegmentHitMatchesBruteForce) {
  const TriangleMesh mesh = MakeSphere(0.05, 3);
  const MeshCollider collider(mesh);
  int hits = 0;
  for (uint64_t k = 0; k < 2000; ++k) {
    Rng rng = Rng::ForStream(5, k);
    const Vec3 a(rng.Uniform(-0.08, 0.08), rng.Uniform(-0.08, 0.08), rng.Uniform(-0.08, 0.08));
    const Vec3 b = a + Vec3(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05));
    double best = 2.0;
    for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
      double s;
      if (SegmentCrossesTriangle(a, b, mesh.Corner(t, 0), mesh.Corner(t, 1), mesh.Corner(t, 2), &s))
        best = std::min(best, s);
    }
    double s = -1.0;
    int tri = -1;
    const bool hit = collider.FirstSegmentHit(a, b, &s, &tri);
    ASSERT_EQ(hit, best <= 1.0) << k;
    if (!hit) continue;
    ++hits;
    EXPECT_EQ(s, best) << k;
    double s_tri;
    EXPECT_TRUE(SegmentCrossesTriangle(a, b, mesh.Corner(tri, 0), mesh.Corner(tri, 1), mesh.Corner(tri, 2), &s_tri));
  }
  EXPECT_GT(hits, 200);
}

}  // namespace
}  // namespace bigrasp
