#include "planner/manipulability_opt.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/pose.h"
#include "planner/planner_test_util.h"

namespace bigrasp {
namespace {

// The IK tolerance of the local re-solves (0.1 mm, 1 mrad) plus rounding.
constexpr double kPosTol = 1.5e-4;
constexpr double kRotTol = 1.5e-3;

void ExpectHandsOnGrasps(const RobotProfile& profile, const BimanualChains& chains,
                         const testing::RandomBimanual& r, const VecX& q) {
  ChainWorkspace ws(chains.arms);
  const Pose X_LR = ChainForward(chains.arms, chains.arms.FromRobotQ(q), ws);
  const Pose X_LR_target = r.X_OL.inverse() * r.X_OR;
  EXPECT_LT(TranslationDistance(X_LR, X_LR_target), kPosTol);
  EXPECT_LT(RotationAngle(X_LR, X_LR_target), kRotTol);
  EXPECT_TRUE(profile.model().WithinLimits(q, 1e-9));
  // And through the tree FK: the same relative pose of the two grasp frames.
  const auto X_BK = profile.model().ForwardKinematics(q);
  const Pose X_LR_tree = profile.X_BG(Side::kLeft, X_BK).inverse() * profile.X_BG(Side::kRight, X_BK);
  EXPECT_LT(TranslationDistance(X_LR_tree, X_LR_target), kPosTol);
}

class ManipOptTest : public ::testing::TestWithParam<ManipOptimizer> {};

TEST_P(ManipOptTest, NeverLowersEitherArmAndKeepsHandsOnGrasps) {
  const RobotProfile profile = RobotProfile::Load(testing::Armar3Profile());
  const BimanualChains chains = BimanualChains::FromProfile(profile);
  BimanualWorkspace ws(chains);
  Rng rng(11);
  ManipOptOptions opt;
  opt.optimizer = GetParam();
  opt.max_iterations = GetParam() == ManipOptimizer::kPaper ? 5 : 30;
  int improved = 0;
  const int n = 8;
  for (int i = 0; i < n; ++i) {
    const auto r = testing::MakeRandomBimanual(profile, chains, rng);
    VecX q = r.q_robot;
    const ManipOptResult res = OptimizeManipulability(chains, r.X_OL, r.X_OR, opt, {}, ws, &q);
    EXPECT_GE(res.after.left, res.before.left);
    EXPECT_GE(res.after.right, res.before.right);
    EXPECT_GE(res.after.sum(), res.before.sum());
    improved += res.after.sum() > res.before.sum() * 1.001;
    // The reported values are those of the returned configuration.
    const ArmManipulability m = ComputeArmManipulability(chains, q, ws);
    EXPECT_NEAR(m.left, res.after.left, 1e-12);
    EXPECT_NEAR(m.right, res.after.right, 1e-12);
    ExpectHandsOnGrasps(profile, chains, r, q);
  }
  // Random configurations are rarely at a local maximum.
  EXPECT_GE(improved, n / 2);
}

TEST_P(ManipOptTest, RespectsFeasibilityPredicate) {
  const RobotProfile profile = RobotProfile::Load(testing::Armar3Profile());
  const BimanualChains chains = BimanualChains::FromProfile(profile);
  BimanualWorkspace ws(chains);
  Rng rng(12);
  const auto r = testing::MakeRandomBimanual(profile, chains, rng);
  ManipOptOptions opt;
  opt.optimizer = GetParam();
  opt.max_iterations = 3;
  VecX q = r.q_robot;
  int calls = 0;
  const auto res = OptimizeManipulability(
      chains, r.X_OL, r.X_OR, opt, [&](const VecX&) { ++calls; return false; }, ws, &q);
  EXPECT_EQ(res.after.sum(), res.before.sum());
  EXPECT_EQ((q - r.q_robot).norm(), 0.0);
  EXPECT_GT(calls, 0);
}

INSTANTIATE_TEST_SUITE_P(Both, ManipOptTest,
                         ::testing::Values(ManipOptimizer::kPaper, ManipOptimizer::kNullspace),
                         [](const auto& param_info) { return std::string(ManipOptimizerName(param_info.param)); });

TEST(ManipOpt, ParseNames) {
  EXPECT_EQ(ParseManipOptimizer("paper"), ManipOptimizer::kPaper);
  EXPECT_EQ(ParseManipOptimizer("nullspace"), ManipOptimizer::kNullspace);
  EXPECT_THROW(ParseManipOptimizer("fast"), Error);
}

}  // namespace
}  // namespace bigrasp
