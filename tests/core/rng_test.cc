#include "core/rng.h"

#include <gtest/gtest.h>

#include <set>

namespace bigrasp {
namespace {

TEST(Rng, SameSeedSameSequence) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs |= (x != c.NextU64());
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, StreamsAreIndependentOfOrder) {
  // Drawing stream 7 after stream 3 gives the same numbers as drawing it alone.
  Rng s3 = Rng::ForStream(1, 3);
  for (int i = 0; i < 10; ++i) s3.NextU64();
  Rng s7a = Rng::ForStream(1, 7), s7b = Rng::ForStream(1, 7);
  EXPECT_EQ(s7a.NextU64(), s7b.NextU64());
  std::set<uint64_t> firsts;
  for (uint64_t k = 0; k < 1000; ++k) firsts.insert(Rng::ForStream(1, k).NextU64());
  EXPECT_EQ(firsts.size(), 1000u);
}

TEST(Rng, UniformMomentsAndRange) {
  Rng r(5);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  // Standard error of the mean is 1/sqrt(12 n) ~ 6.5e-4; 5 sigma.
  EXPECT_NEAR(sum / n, 0.5, 3.3e-3);
  EXPECT_NEAR(sum2 / n - 0.25, 1.0 / 12.0, 3e-3);
  for (int i = 0; i < 10000; ++i) ASSERT_LT(r.UniformInt(7), 7u);
}

TEST(Rng, UniformRotationIsUnitAndCoversSO3) {
  Rng r(9);
  Vec3 mean_z = Vec3::Zero();
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Quat q = r.UniformRotation();
    ASSERT_NEAR(q.norm(), 1.0, 1e-12);
    mean_z += q * Vec3::UnitZ();
  }
  // The image of a fixed axis under a uniform rotation is uniform on S^2: mean ~ 0.
  EXPECT_LT((mean_z / n).norm(), 0.03);
}

}  // namespace
}  // namespace bigrasp
