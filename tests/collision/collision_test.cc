#include "collision/collision.h"

#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"

namespace bigrasp {
namespace {

Pose At(double x, double y, double z) {
  Pose X = Pose::Identity();
  X.translation() = Vec3(x, y, z);
  return X;
}

// A box as a 12-triangle mesh (outward CCW), independent of the geometry layer's generators.
TriangleMesh BoxMesh(const Vec3& size) {
  TriangleMesh m;
  const Vec3 h = 0.5 * size;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  m.source = "box12";
  return m;
}

Pose RandomPose(Rng& rng, double spread) {
  Pose X = Pose::Identity();
  X.linear() = rng.UniformRotation().toRotationMatrix();
  X.translation() = Vec3(rng.Uniform(-spread, spread), rng.Uniform(-spread, spread), rng.Uniform(-spread, spread));
  return X;
}

TEST(CollisionTest, BoxBoxKnownPlacements) {
  const CollisionGeometry a = CollisionGeometry::Box(Vec3(1, 1, 1));
  const CollisionGeometry b = CollisionGeometry::Box(Vec3(0.5, 0.5, 0.5));
  EXPECT_TRUE(Collide(a, At(0, 0, 0), b, At(0.7, 0, 0)));   // overlap 0.05
  EXPECT_FALSE(Collide(a, At(0, 0, 0), b, At(0.8, 0, 0)));  // gap 0.05
  EXPECT_NEAR(Distance(a, At(0, 0, 0), b, At(0.8, 0, 0)), 0.05, 1e-6);
  EXPECT_EQ(Distance(a, At(0, 0, 0), b, At(0.7, 0, 0)), 0.0);
  EXPECT_TRUE(Collide(a, At(0, 0, 0), b, At(0.3, 0.3, 0.3)));
  // Rotated 45 deg about z: the small box's corner reaches 0.25 * sqrt(2) = 0.354 from its centre.
  Pose X = At(0.85, 0, 0);
  X.linear() = Eigen::AngleAxisd(M_PI / 4, Vec3::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(Collide(a, At(0, 0, 0), b, X));  // corner at 0.85 - 0.354 = 0.496 < 0.5
  X.translation().x() = 0.86;
  EXPECT_FALSE(Collide(a, At(0, 0, 0), b, X));  // corner at 0.506
  EXPECT_NEAR(Distance(a, At(0, 0, 0), b, X), 0.86 - 0.25 * std::sqrt(2.0) - 0.5, 1e-6);
}

TEST(CollisionTest, TouchingBoxes) {
  // Documented behaviour (collision.h): exact face contact collides, a 1e-9 m gap does not.
  const CollisionGeometry a = CollisionGeometry::Box(Vec3(1, 1, 1));
  EXPECT_TRUE(Collide(a, At(0, 0, 0), a, At(1.0, 0, 0)));
  EXPECT_FALSE(Collide(a, At(0, 0, 0), a, At(1.0 + 1e-9, 0, 0)));
  EXPECT_FALSE(Collide(a, At(0, 0, 0), a, At(1.0 + 1e-6, 0, 0)));
}

TEST(CollisionTest, MeshAgreesWithPrimitive) {
  // The box primitive and its 12-triangle mesh give the same answers against primitives, except
  // when the other shape is entirely inside the (hollow) mesh, which the test avoids by keeping the
  // other shapes larger than 0.3 in some extent or outside.
  const Vec3 size(0.3, 0.2, 0.4);
  const CollisionGeometry box = CollisionGeometry::Box(size);
  const CollisionGeometry mesh = CollisionGeometry::FromMesh(BoxMesh(size));
  EXPECT_EQ(mesh.num_triangles(), 12);
  EXPECT_TRUE(mesh.local_bounds().isApprox(box.local_bounds(), 1e-12));
  const std::vector<CollisionGeometry> others = {CollisionGeometry::Box(Vec3(0.5, 0.1, 0.1)),
                                                 CollisionGeometry::Sphere(0.25), CollisionGeometry::Cylinder(0.05, 0.6),
                                                 CollisionGeometry::Capsule(0.04, 0.5)};
  Rng rng(1);
  int hits = 0, agree = 0, compared = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const CollisionGeometry& other = others[trial % others.size()];
    const Pose X_WA = RandomPose(rng, 0.1), X_WB = RandomPose(rng, 0.5);
    const bool prim = Collide(box, X_WA, other, X_WB);
    // Skip "other inside the box" (mesh surface untouched): detect by the primitive distance of the
    // other's centre being deep inside.
    const Vec3 c_A = X_WA.inverse() * X_WB.translation();
    if ((c_A.cwiseAbs() - 0.5 * size).maxCoeff() < 0 && !Collide(mesh, X_WA, other, X_WB)) continue;
    const double d = Distance(box, X_WA, other, X_WB);
    if (d > 0 && d < 1e-6) continue;  // grazing: either answer is fine
    ++compared;
    hits += prim;
    agree += (prim == Collide(mesh, X_WA, other, X_WB));
    if (!prim) {
      EXPECT_NEAR(Distance(mesh, X_WA, other, X_WB), d, 2e-6) << "trial " << trial << " mesh-mesh "
          << (trial % 4 == 0 ? Distance(mesh, X_WA, CollisionGeometry::FromMesh(BoxMesh(Vec3(0.5, 0.1, 0.1))), X_WB) : -1.0);
    }
  }
  EXPECT_EQ(agree, compared);
  EXPECT_GT(hits, 100);
  EXPECT_GT(compared - hits, 100);
}

TEST(CollisionTest, CollideAgreesWithDistanceOnRandomPairs) {
  const std::vector<CollisionGeometry> shapes = {
      CollisionGeometry::Box(Vec3(0.2, 0.3, 0.1)), CollisionGeometry::Sphere(0.12),
      CollisionGeometry::Cylinder(0.06, 0.3), CollisionGeometry::Capsule(0.05, 0.2),
      CollisionGeometry::FromMesh(BoxMesh(Vec3(0.25, 0.1, 0.15)))};
  Rng rng(2);
  int collisions = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const CollisionGeometry& a = shapes[rng.UniformInt(shapes.size())];
    const CollisionGeometry& b = shapes[rng.UniformInt(shapes.size())];
    const Pose X_WA = RandomPose(rng, 0.2), X_WB = RandomPose(rng, 0.2);
    const bool c = Collide(a, X_WA, b, X_WB);
    const double d = Distance(a, X_WA, b, X_WB);
    collisions += c;
    // FCL's GJK-based distance has a 1e-6 m tolerance: within it either answer is acceptable.
    if (c) {
      EXPECT_LE(d, 1e-6) << "trial " << trial;
    } else {
      EXPECT_GT(d, 0.0) << "trial " << trial;
    }
  }
  EXPECT_GT(collisions, 100);
  EXPECT_LT(collisions, 900);
}

TEST(CollisionTest, BadInputThrows) {
  TriangleMesh empty;
  empty.source = "empty.obj";
  try {
    CollisionGeometry::FromMesh(empty);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "collision mesh 'empty.obj': 0 triangles; expected a triangle mesh");
  }
  EXPECT_THROW(CollisionGeometry::Box(Vec3(1, 0, 1)), Error);
  EXPECT_THROW(CollisionGeometry::Sphere(-1), Error);
  TriangleMesh bad = BoxMesh(Vec3(1, 1, 1));
  bad.triangles[3][1] = 8;
  EXPECT_THROW(CollisionGeometry::FromMesh(bad), Error);
}

// A chain of 5 boxes along x, adjacent ones overlapping, plus an object sphere.
CollisionWorld ChainWorld() {
  CollisionWorld world;
  for (int i = 0; i < 5; ++i) world.AddShape(CollisionGeometry::Box(Vec3(0.12, 0.05, 0.05)), i, 0);
  world.AddShape(CollisionGeometry::Sphere(0.05), 5, 1);
  return world;
}

std::vector<Pose> ChainPoses(double object_y) {
  std::vector<Pose> X;
  for (int i = 0; i < 5; ++i) X.push_back(At(0.1 * i, 0, 0));  // neighbours overlap by 0.02
  X.push_back(At(0.2, object_y, 0));
  return X;
}

TEST(CollisionWorldTest, IgnoredPairsAreIgnored) {
  CollisionWorld world = ChainWorld();
  {
    CollisionWorldState state(world);
    state.SetPoses(ChainPoses(1.0));
    CollisionPair pair;
    ASSERT_TRUE(state.AnyCollision(CollisionFilter::SelfCollision(0), &pair));
    EXPECT_EQ(pair.body_b, pair.body_a + 1);
    EXPECT_EQ(state.AllCollisions(CollisionFilter::SelfCollision(0)).size(), 4u);
    EXPECT_FALSE(state.AnyCollision(CollisionFilter::Between(0, 1)));
  }
  for (int i = 0; i + 1 < 5; ++i) world.IgnorePair(i + 1, i);
  EXPECT_TRUE(world.IsIgnored(2, 3));
  EXPECT_FALSE(world.IsIgnored(1, 3));
  CollisionWorldState state(world);
  state.SetPoses(ChainPoses(1.0));
  EXPECT_FALSE(state.AnyCollision(CollisionFilter::SelfCollision(0)));
  // Fold body 4 back onto body 1 (not an ignored pair): collision again.
  std::vector<Pose> X = ChainPoses(1.0);
  X[4] = At(0.1, 0.01, 0);
  state.SetPoses(X);
  CollisionPair pair;
  ASSERT_TRUE(state.AnyCollision(CollisionFilter::SelfCollision(0), &pair));
  EXPECT_TRUE(pair.body_a == 4 || pair.body_b == 4);
  // Body 4 now overlaps bodies 0, 1 and 2 (none ignored against 4); 3-4 is ignored.
  EXPECT_EQ(state.AllCollisions(CollisionFilter::SelfCollision(0)).size(), 3u);
  // Robot vs object.
  state.SetPoses(ChainPoses(1.0));
  EXPECT_FALSE(state.AnyCollision(CollisionFilter::Between(0, 1)));
  state.SetBodyPose(5, At(0.2, 0.06, 0));
  EXPECT_TRUE(state.AnyCollision(CollisionFilter::Between(0, 1), &pair));
  EXPECT_EQ(pair.body_a == 5 || pair.body_b == 5, true);
  EXPECT_THROW(state.SetPoses(std::vector<Pose>(3, Pose::Identity())), Error);
}

TEST(CollisionWorldTest, WorldAgreesWithPairwiseCollide) {
  CollisionWorld world = ChainWorld();
  world.IgnorePair(0, 1);
  Rng rng(4);
  CollisionWorldState state(world);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Pose> X;
    for (int b = 0; b < world.num_bodies(); ++b) X.push_back(RandomPose(rng, 0.12));
    state.SetPoses(X);
    bool self = false, object = false;
    for (int i = 0; i < world.num_shapes(); ++i)
      for (int j = i + 1; j < world.num_shapes(); ++j) {
        const auto& si = world.shapes()[i];
        const auto& sj = world.shapes()[j];
        if (world.IsIgnored(si.body, sj.body)) continue;
        const bool c = Collide(si.geometry, X[si.body] * si.X_BG, sj.geometry, X[sj.body] * sj.X_BG);
        if (si.group == 0 && sj.group == 0) self |= c;
        if (si.group != sj.group) object |= c;
      }
    EXPECT_EQ(state.AnyCollision(CollisionFilter::SelfCollision(0)), self);
    EXPECT_EQ(state.AnyCollision(CollisionFilter::Between(0, 1)), object);
  }
}

TEST(CollisionWorldTest, ConcurrentQueriesMatchSerial) {
  TriangleMesh object = BoxMesh(Vec3(0.2, 0.2, 0.2));
  CollisionWorld world = ChainWorld();
  world.AddShape(CollisionGeometry::FromMesh(object), 6, 1);  // shared mesh geometry
  std::vector<std::vector<Pose>> configs;
  Rng rng(6);
  for (int k = 0; k < 400; ++k) {
    std::vector<Pose> X;
    for (int b = 0; b < world.num_bodies(); ++b) X.push_back(RandomPose(rng, 0.15));
    configs.push_back(X);
  }
  std::vector<int> serial(configs.size()), parallel(configs.size());
  {
    CollisionWorldState state(world);
    for (size_t k = 0; k < configs.size(); ++k) {
      state.SetPoses(configs[k]);
      serial[k] = state.AnyCollision(CollisionFilter::SelfCollision(0)) * 2 + state.AnyCollision(CollisionFilter::Between(0, 1));
    }
  }
  auto work = [&](size_t begin) {
    CollisionWorldState state(world);
    for (size_t k = begin; k < configs.size(); k += 2) {
      state.SetPoses(configs[k]);
      parallel[k] = state.AnyCollision(CollisionFilter::SelfCollision(0)) * 2 + state.AnyCollision(CollisionFilter::Between(0, 1));
    }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  EXPECT_EQ(serial, parallel);
}

}  // namespace
}  // namespace bigrasp
