// Issue 27: every inside/outside decision on an inward-wound copy of each shared mesh. The winding-
// blind ones (Embree crossing parity and hit distances, FCL collisions) agree on the raw copy; the
// winding-dependent ones (the medial axis's normal vote and winding numbers, hence the candidates)
// differ on the raw copy and agree once the load-time repair has run, which PrepareObject does.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "collision/collision.h"
#include "core/rng.h"
#include "geometry/mesh_analysis.h"
#include "geometry/mesh_io.h"
#include "geometry/mesh_repair.h"
#include "medial/candidates.h"
#include "medial/medial_axis.h"
#include "raycast/ray_scene.h"
#include "shared_data.h"

namespace bigrasp {
namespace {

Vec3 RandomIn(Rng& rng, const Eigen::AlignedBox3d& box) {
  return box.min() + Vec3(rng.Uniform(), rng.Uniform(), rng.Uniform()).cwiseProduct(box.sizes());
}

Vec3 RandomDir(Rng& rng) {
  Vec3 d;
  do d = Vec3(2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1);
  while (d.squaredNorm() > 1 || d.squaredNorm() < 1e-6);
  return d.normalized();
}

void CheckMesh(const std::string& path, double scale) {
  SCOPED_TRACE(path);
  MeshLoadOptions lo;
  lo.scale = scale;
  const TriangleMesh m = LoadMesh(path, lo);
  const TriangleMesh inward = ReverseWinding(m);
  Eigen::AlignedBox3d box = m.Bounds();
  box.extend(box.min() - 0.2 * box.sizes());
  box.extend(box.max() + 0.2 * box.sizes());

  // Embree: the same crossings and the same first hit, with the face normal reversed.
  const RayScene ra(m), rb(inward);
  Rng rng(3);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 o = RandomIn(rng, box), d = RandomDir(rng);
    EXPECT_EQ(ra.CountCrossings(o, d), rb.CountCrossings(o, d));
    const auto ha = ra.Intersect(o, d), hb = rb.Intersect(o, d);
    ASSERT_EQ(ha.has_value(), hb.has_value());
    if (!ha) continue;
    ++hits;
    EXPECT_EQ(ha->triangle, hb->triangle);
    EXPECT_NEAR(ha->t, hb->t, 1e-6 * (1 + ha->t));
    EXPECT_NEAR(ha->normal.dot(hb->normal), -1.0, 1e-9);
  }
  EXPECT_GT(hits, 30);

  // FCL: a probe box at random poses collides with both or neither.
  const CollisionGeometry ga = CollisionGeometry::FromMesh(m), gb = CollisionGeometry::FromMesh(inward);
  const CollisionGeometry probe = CollisionGeometry::Box(0.1 * box.sizes());
  int collisions = 0;
  for (int i = 0; i < 200; ++i) {
    Pose X = Pose::Identity();
    X.linear() = Eigen::Quaterniond(rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5)
                     .normalized()
                     .toRotationMatrix();
    X.translation() = RandomIn(rng, m.Bounds());
    const bool a = Collide(ga, Pose::Identity(), probe, X), b = Collide(gb, Pose::Identity(), probe, X);
    EXPECT_EQ(a, b);
    collisions += a;
  }
  EXPECT_GT(collisions, 10);

  // The medial axis and the candidates: different on the raw copy, identical after the repair.
  MedialOptions mo;
  mo.num_samples = 6000;
  CandidateOptions co;
  co.max_radius = 0.05;
  const MedialAxis raw_a = ComputeMedialAxis(m, mo, 1), raw_b = ComputeMedialAxis(inward, mo, 1);
  if (AnalyzeMesh(m).closed) {
    EXPECT_NE(raw_a.spheres.size(), raw_b.spheres.size()) << "the raw copy should differ";
  }
  TriangleMesh fa = m, fb = inward;
  RepairObjectMesh(&fa);
  RepairObjectMesh(&fb);
  const MedialAxis aa = ComputeMedialAxis(fa, mo, 1), ab = ComputeMedialAxis(fb, mo, 1);
  ASSERT_EQ(aa.spheres.size(), ab.spheres.size());
  for (size_t i = 0; i < aa.spheres.size(); ++i) {
    ASSERT_EQ(aa.spheres[i].p_OS, ab.spheres[i].p_OS);
    ASSERT_EQ(aa.spheres[i].radius, ab.spheres[i].radius);
  }
  const auto ca = ComputeCandidates(aa, co), cb = ComputeCandidates(ab, co);
  ASSERT_EQ(ca.size(), cb.size());
  for (size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i].p_OG, cb[i].p_OG);
    EXPECT_EQ(ca[i].approach_O, cb[i].approach_O);
  }
}

TEST(InwardCopy, EveryInsideOutsideDecisionAgreesOnTheSharedMeshes) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string dir = testing::SharedDataDir() + "/objects/";
  CheckMesh(dir + "ycb_006_mustard_bottle.obj", 2.0);
  CheckMesh(dir + "ycb_003_cracker_box.obj", 2.0);
  CheckMesh(dir + "vase_aws_collision.dae", 2.0);
  CheckMesh(dir + "vase_aws.dae", 2.0);
  CheckMesh(dir + "car_wheel.dae", 1.0);
  CheckMesh(dir + "saucepan.dae", 1.0);
  CheckMesh(dir + "bicycle_pybullet.stl", 0.62);
}

TEST(InwardCopy, EveryInsideOutsideDecisionAgreesOnTheBundledObjects) {
  for (const char* f : {"vase.obj", "box.obj", "bowl.obj"}) CheckMesh(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/" + f, 1.0);
}

}  // namespace
}  // namespace bigrasp
