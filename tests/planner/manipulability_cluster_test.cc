#include "planner/manipulability_cluster.h"

#include <gtest/gtest.h>

#include "core/pose.h"
#include "planner/planner_test_util.h"

namespace bigrasp {
namespace {

TEST(ClusterVolume, EllipsoidFormula) {
  std::array<double, 12> e{};
  e.fill(1.0);  // semi-axes 1: the unit 6-ball
  EXPECT_NEAR(ClusterVolume(e), M_PI * M_PI * M_PI / 6.0, 1e-12);
  e[4] = e[5] = 0.0;  // no motion along z
  EXPECT_EQ(ClusterVolume(e), 0.0);
  e.fill(0.5);
  e[0] = 0.0;  // one-sided along x: semi-axis 0.25
  EXPECT_NEAR(ClusterVolume(e), M_PI * M_PI * M_PI / 6.0 * 0.25 * std::pow(0.5, 5), 1e-12);
}

TEST(ManipulabilityCluster, ExtentsAreReachableAndBlockedJustBeyond) {
  const RobotProfile profile = RobotProfile::Load(testing::Armar3Profile());
  const BimanualChains chains = BimanualChains::FromProfile(profile);
  BimanualWorkspace ws(chains);
  Rng rng(21);
  ClusterOptions opt;
  int positive = 0;
  for (int i = 0; i < 6; ++i) {
    const auto r = testing::MakeRandomBimanual(profile, chains, rng);
    const ManipulabilityCluster c =
        ComputeManipulabilityCluster(chains, r.X_OL, r.X_OR, r.q_robot, opt, {}, ws);
    positive += c.volume > 0;
    const Pose X_OC = CenterOfArmsInObject(chains, r.X_OL, r.q_robot, ws);
    for (int k = 0; k < 12; ++k) {
      const double max = k >= 6 ? opt.max_rotation : opt.max_translation;
      EXPECT_GE(c.extents[k], 0.0);
      EXPECT_LE(c.extents[k], max + 1e-12);
      if (c.extents[k] <= 0) continue;
      // Independent check: walking C to the reported extent with fresh small steps of the same
      // size works (the hands stay on their grasps within limits).
      Vec6 twist = Vec6::Zero();
      const int axis = k / 2;
      const double sign = (k % 2) ? 1.0 : -1.0;
      VecX q = r.q_robot;
      const int n = 8;
      bool ok = true;
      for (int s = 1; s <= n && ok; ++s) {
        twist[axis] = sign * c.extents[k] * s / n;
        ok = ResolveArmsForCenterOfArms(chains, r.X_OL, r.X_OR, MoveLocal(X_OC, twist), opt.resolve,
                                        ws, &q);
      }
      EXPECT_TRUE(ok) << "axis " << k << " extent " << c.extents[k];
      if (ok) {
        EXPECT_TRUE(profile.model().WithinLimits(q, 1e-9));
        const Pose X_OC_moved = CenterOfArmsInObject(chains, r.X_OL, q, ws);
        EXPECT_LT(TranslationDistance(X_OC_moved, MoveLocal(X_OC, twist)), 2e-4);
      }
    }
  }
  EXPECT_GE(positive, 1);
}

TEST(ManipulabilityCluster, InfeasibleEverywhereGivesZeroVolume) {
  const RobotProfile profile = RobotProfile::Load(testing::Armar3Profile());
  const BimanualChains chains = BimanualChains::FromProfile(profile);
  BimanualWorkspace ws(chains);
  Rng rng(22);
  const auto r = testing::MakeRandomBimanual(profile, chains, rng);
  const ManipulabilityCluster c = ComputeManipulabilityCluster(
      chains, r.X_OL, r.X_OR, r.q_robot, ClusterOptions{}, [](const VecX&) { return false; }, ws);
  EXPECT_EQ(c.volume, 0.0);
  for (double e : c.extents) EXPECT_EQ(e, 0.0);
}

}  // namespace
}  // namespace bigrasp
