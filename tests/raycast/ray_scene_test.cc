#include "raycast/ray_scene.h"

#include <gtest/gtest.h>

#include <thread>

#include "core/rng.h"
#include "geometry/primitives.h"

namespace bigrasp {
namespace {

// Embree works in float32: distances to ~1e-6 relative; the tessellated sphere is within
// r (1 - cos(edge angle / 2)) of the true sphere.
constexpr double kFloatTol = 1e-5;

TEST(RayScene, HitsBoxFaceWithOutwardNormal) {
  const RayScene scene(MakeBox(Vec3(0.2, 0.4, 0.6)));
  const auto hit = scene.Intersect(Vec3(1, 0.05, 0.1), Vec3(-2, 0, 0));
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 0.9, kFloatTol);
  EXPECT_NEAR(hit->point.x(), 0.1, kFloatTol);
  EXPECT_NEAR(hit->normal.x(), 1.0, 1e-12);
  EXPECT_FALSE(scene.Intersect(Vec3(1, 0.05, 0.1), Vec3(-1, 0, 0), 0.5).has_value());  // tmax short
  EXPECT_FALSE(scene.Intersect(Vec3(1, 0.05, 0.1), Vec3(1, 0, 0)).has_value());
  EXPECT_TRUE(scene.Occluded(Vec3(1, 0.05, 0.1), Vec3(-1, 0, 0)));
  EXPECT_EQ(scene.CountCrossings(Vec3(1, 0.05, 0.1), Vec3(-1, 0, 0)), 2);
}

TEST(RayScene, ConcurrentQueriesMatchSerial) {
  const RayScene scene(MakeSphere(0.3, 4));
  const int n = 4000;
  std::vector<double> serial(n), parallel(n);
  auto ray = [&](int i, std::vector<double>& out) {
    Rng rng = Rng::ForStream(3, i);
    const Vec3 d = rng.UnitVector();
    const auto hit = scene.Intersect(Vec3::Zero(), d);
    out[i] = hit ? hit->t : -1.0;
  };
  for (int i = 0; i < n; ++i) ray(i, serial);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      for (int i = k; i < n; i += 4) ray(i, parallel);
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(serial[i], parallel[i]);
    EXPECT_NEAR(serial[i], 0.3, 0.3 * 2e-3);
  }
}

}  // namespace
}  // namespace bigrasp
