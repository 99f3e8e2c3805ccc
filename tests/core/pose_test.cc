#include "core/pose.h"

#include <gtest/gtest.h>

#include "core/rng.h"

namespace bigrasp {
namespace {

TEST(Pose, RpyRoundTrip) {
  Rng r(1);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 rpy(r.Uniform(-M_PI, M_PI), r.Uniform(-1.5, 1.5), r.Uniform(-M_PI, M_PI));
    const Mat3 R = RotationFromRpy(rpy.x(), rpy.y(), rpy.z());
    const Vec3 back = RpyFromRotation(R);
    EXPECT_LT((RotationFromRpy(back.x(), back.y(), back.z()) - R).norm(), 1e-9);
  }
}

TEST(Pose, RpyMatchesUrdfConvention) {
  // URDF: rpy="0 0 pi/2" turns x into y.
  const Mat3 R = RotationFromRpy(0, 0, M_PI / 2);
  EXPECT_LT((R * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-12);
  // Fixed-axis order: roll about x first, then pitch about (fixed) y.
  const Mat3 R2 = RotationFromRpy(M_PI / 2, M_PI / 2, 0);
  EXPECT_LT((R2 - Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix() *
                      Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix())
                .norm(),
            1e-12);
}

TEST(Pose, QuatRoundTripAndCanonicalSign) {
  Rng r(2);
  for (int i = 0; i < 100; ++i) {
    Pose X = Pose::Identity();
    X.linear() = r.UniformRotation().toRotationMatrix();
    X.translation() = Vec3(r.Uniform(), r.Uniform(), r.Uniform());
    const auto v = PoseToXyzQuat(X);
    EXPECT_GE(v[3], 0.0);
    const Pose Y = PoseFromXyzQuat(Vec3(v[0], v[1], v[2]), v[3], v[4], v[5], v[6]);
    EXPECT_LT((X.matrix() - Y.matrix()).norm(), 1e-12);
  }
}

TEST(Pose, ErrorIsZeroAtTargetAndLogExpInverse) {
  Rng r(3);
  for (int i = 0; i < 100; ++i) {
    const Vec3 w = r.UnitVector() * r.Uniform(0, 3.1);
    EXPECT_LT((RotationLog(RotationExp(w)) - w).norm(), 1e-9);
    Pose X = Pose::Identity();
    X.linear() = RotationExp(w);
    EXPECT_LT(PoseErrorInA(X, X).norm(), 1e-12);
  }
}

TEST(Pose, MoveLocalComposes) {
  Pose X = PoseFromXyzRpy(Vec3(1, 2, 3), Vec3(0.1, 0.2, 0.3));
  Vec6 t;
  t << 0.1, 0, 0, 0, 0, 0;
  const Pose Y = MoveLocal(X, t);
  EXPECT_LT((Y.translation() - (X.translation() + 0.1 * X.linear().col(0))).norm(), 1e-12);
}

}  // namespace
}  // namespace bigrasp
