#include "kinematics/chain.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"
#include "kinematics/alloc_counter.h"
#include "kinematics/test_util.h"

namespace bigrasp {
namespace {

using testing::Armar3;
using testing::FiniteDifferenceJacobian;
using testing::Pr2;
using testing::Yumi;

// Central differences with h = 1e-6 have truncation error ~h^2 |X'''| ~ 1e-12 and round-off error
// ~eps |p| / h ~ 2e-10 (|p| ~ 1 m); 1e-5 leaves a wide margin yet catches any wrong axis, sign,
// lever arm or mimic multiplier (those give errors of order 1e-2 .. 1).
constexpr double kFdStep = 1e-6;
constexpr double kFdTolerance = 1e-5;
// Chain FK vs composing the tree FK: both are products of the same transforms, so they agree to
// round-off (~1e-15 per product); 1e-12 m / rad.
constexpr double kComposeTolerance = 1e-12;

VecX RandomRobotQ(const RobotModel& model, Rng& rng) {
  VecX q(model.num_q());
  for (int i = 0; i < model.num_q(); ++i) q[i] = rng.Uniform(model.q_lower()[i], model.q_upper()[i]);
  return q;
}

void ExpectJacobianMatchesFiniteDifferences(const Chain& chain, uint64_t seed, int samples = 25) {
  ChainWorkspace ws(chain);
  Mat6X J(6, chain.dof());
  for (int s = 0; s < samples; ++s) {
    Rng rng = Rng::ForStream(seed, s);
    VecX q(chain.dof());
    for (int i = 0; i < chain.dof(); ++i) q[i] = rng.Uniform(chain.lower()[i], chain.upper()[i]);
    Pose X_AB;
    ChainJacobian(chain, q, ws, &J, &X_AB);
    const Mat6X J_fd = FiniteDifferenceJacobian(chain, q, kFdStep, ws);
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), kFdTolerance)
        << chain.from_link() << " -> " << chain.to_link() << " sample " << s << "\nJ=\n"
        << J << "\nJ_fd=\n"
        << J_fd;
    // The pose returned with the Jacobian equals ChainForward.
    EXPECT_LT(TranslationDistance(X_AB, ChainForward(chain, q, ws)), kComposeTolerance);
  }
}

TEST(ChainTest, ArmarJacobiansMatchFiniteDifferences) {
  const auto& p = Armar3();
  ExpectJacobianMatchesFiniteDifferences(p.ArmsChain(), 11);
  ExpectJacobianMatchesFiniteDifferences(p.BaseChain(), 12);
  ExpectJacobianMatchesFiniteDifferences(p.ArmChain(Side::kLeft), 13);
  ExpectJacobianMatchesFiniteDifferences(p.ArmChain(Side::kRight), 14);
}

TEST(ChainTest, Pr2AndYumiJacobiansMatchFiniteDifferences) {
  BIGRASP_NEEDS_SHARED_DATA();
  for (const RobotProfile* p : {&Pr2(), &Yumi()}) {
    SCOPED_TRACE(p->name());
    ExpectJacobianMatchesFiniteDifferences(p->ArmsChain(), 21);
    ExpectJacobianMatchesFiniteDifferences(p->ArmChain(Side::kLeft), 22);
    ExpectJacobianMatchesFiniteDifferences(p->ArmChain(Side::kRight), 23);
  }
  ExpectJacobianMatchesFiniteDifferences(Pr2().BaseChain(), 24);  // prismatic torso
}

TEST(ChainTest, ChainsEqualTreeForwardKinematics) {
  BIGRASP_NEEDS_SHARED_DATA();
  for (const RobotProfile* p : {&Armar3(), &Pr2(), &Yumi()}) {
    SCOPED_TRACE(p->name());
    const RobotModel& model = p->model();
    const Chain arms = p->ArmsChain(), base = p->BaseChain();
    const Chain left = p->ArmChain(Side::kLeft), right = p->ArmChain(Side::kRight);
    ChainWorkspace ws(arms);
    ChainWorkspace ws_small(base);
    ChainWorkspace ws_left(left), ws_right(right);
    const int coa = model.LinkIndex(p->center_of_arms_link());
    std::vector<Pose> X_BK;
    for (int s = 0; s < 50; ++s) {
      Rng rng = Rng::ForStream(31, s);
      VecX q = RandomRobotQ(model, rng);
      p->SetHandClosure(Side::kLeft, 0.0, &q);  // chains freeze mimic masters at the open hand
      p->SetHandClosure(Side::kRight, 0.0, &q);
      model.ForwardKinematics(q, &X_BK);
      const Pose X_BL = p->X_BG(Side::kLeft, X_BK);
      const Pose X_BR = p->X_BG(Side::kRight, X_BK);
      const Pose X_BC = X_BK[coa];
      const Pose X_LR = X_BL.inverse() * X_BR;
      const Pose X_LR_chain = ChainForward(arms, arms.FromRobotQ(q), ws);
      EXPECT_LT(TranslationDistance(X_LR, X_LR_chain), kComposeTolerance);
      EXPECT_LT((X_LR.linear() - X_LR_chain.linear()).cwiseAbs().maxCoeff(), kComposeTolerance);
      const Pose X_BC_chain = ChainForward(base, base.FromRobotQ(q), ws_small);
      EXPECT_LT((X_BC.matrix() - X_BC_chain.matrix()).cwiseAbs().maxCoeff(), kComposeTolerance);
      const Pose X_CL = ChainForward(left, left.FromRobotQ(q), ws_left);
      const Pose X_CR = ChainForward(right, right.FromRobotQ(q), ws_right);
      EXPECT_LT(((X_BC.inverse() * X_BL).matrix() - X_CL.matrix()).cwiseAbs().maxCoeff(), kComposeTolerance);
      EXPECT_LT(((X_BC.inverse() * X_BR).matrix() - X_CR.matrix()).cwiseAbs().maxCoeff(), kComposeTolerance);
    }
  }
}

TEST(ChainTest, RobotQRoundTrip) {
  const auto& p = Armar3();
  const Chain arms = p.ArmsChain();
  ASSERT_EQ(arms.dof(), 14);
  EXPECT_EQ(arms.joint_names().front(), "Wrist_2_L");
  EXPECT_EQ(arms.joint_names().back(), "Wrist_2_R");
  Rng rng(5);
  VecX q_chain(arms.dof());
  for (int i = 0; i < arms.dof(); ++i) q_chain[i] = rng.Uniform(arms.lower()[i], arms.upper()[i]);
  VecX q_robot = p.model().ZeroQ();
  arms.ToRobotQ(q_chain, &q_robot);
  EXPECT_EQ(arms.FromRobotQ(q_robot), q_chain);
  for (int i = 0; i < arms.dof(); ++i) {
    EXPECT_EQ(q_robot[p.model().QIndex(arms.joint_names()[i])], q_chain[i]);
  }
}

// PR2's gripper: one actuated joint, five mimic joints (multipliers +1 and -1).
TEST(ChainTest, MimicJointsFollowTheirMasterInsideAChain) {
  BIGRASP_NEEDS_SHARED_DATA();
  const RobotModel& model = Pr2().model();
  // Path l_finger_tip -> l_finger -> palm -> r_finger -> r_finger_tip: master (going up) + mimics.
  const Chain chain = Chain::Between(model, "r_gripper_l_finger_tip_link", Pose::Identity(),
                                     "r_gripper_r_finger_tip_link", Pose::Identity());
  ASSERT_EQ(chain.dof(), 1);
  EXPECT_EQ(chain.joint_names()[0], "r_gripper_l_finger_joint");
  EXPECT_EQ(chain.num_moving_joints(), 4);
  ExpectJacobianMatchesFiniteDifferences(chain, 41);
  ChainWorkspace ws(chain);
  const int tip_l = model.LinkIndex("r_gripper_l_finger_tip_link");
  const int tip_r = model.LinkIndex("r_gripper_r_finger_tip_link");
  for (double v : {0.0, 0.2, 0.548}) {
    VecX q = model.ZeroQ();
    q[model.QIndex("r_gripper_l_finger_joint")] = v;
    const auto X_BK = model.ForwardKinematics(q);
    const Pose expected = X_BK[tip_l].inverse() * X_BK[tip_r];
    const Pose got = ChainForward(chain, chain.FromRobotQ(q), ws);
    EXPECT_LT((expected.matrix() - got.matrix()).cwiseAbs().maxCoeff(), kComposeTolerance) << v;
  }
}

TEST(ChainTest, MimicWithMasterOffThePathIsFrozenAtQFixed) {
  BIGRASP_NEEDS_SHARED_DATA();
  const RobotModel& model = Pr2().model();
  VecX q_fixed = model.ZeroQ();
  q_fixed[model.QIndex("r_gripper_l_finger_joint")] = 0.3;
  const Chain chain = Chain::Between(model, "r_gripper_palm_link", Pose::Identity(),
                                     "r_gripper_r_finger_tip_link", Pose::Identity(), q_fixed);
  EXPECT_EQ(chain.dof(), 0);
  ChainWorkspace ws(chain);
  const auto X_BK = model.ForwardKinematics(q_fixed);
  const Pose expected = X_BK[model.LinkIndex("r_gripper_palm_link")].inverse() *
                        X_BK[model.LinkIndex("r_gripper_r_finger_tip_link")];
  const Pose got = ChainForward(chain, VecX(0), ws);
  EXPECT_LT((expected.matrix() - got.matrix()).cwiseAbs().maxCoeff(), kComposeTolerance);
}

TEST(ChainTest, JacobianAndForwardDoNotAllocate) {
  const Chain chain = Armar3().ArmsChain();
  ChainWorkspace ws(chain);
  Mat6X J(6, chain.dof());
  VecX q = chain.MidQ();
  Pose X_AB;
  double sink = 0;
  if (!testing::AllocationCountingAvailable()) GTEST_SKIP() << "sanitizer build";
  testing::StartCountingAllocations();
  for (int i = 0; i < 100; ++i) {
    q[i % chain.dof()] += 1e-3;
    ChainJacobian(chain, q, ws, &J, &X_AB);
    sink += ChainForward(chain, q, ws).translation().x() + J(0, 0);
  }
  testing::StopCountingAllocations();
  EXPECT_EQ(testing::AllocationCount(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
  // The counter itself works: a VecX allocates.
  if (!testing::AllocationCountingAvailable()) GTEST_SKIP() << "sanitizer build";
  testing::StartCountingAllocations();
  VecX v(100);
  v.setZero();
  testing::StopCountingAllocations();
  EXPECT_GE(testing::AllocationCount(), 1u);
}

TEST(ChainTest, TreeForwardKinematicsDoesNotAllocateWhenPresized) {
  const RobotModel& model = Armar3().model();
  std::vector<Pose> X_BK(model.num_links());
  VecX q = model.ZeroQ();
  if (!testing::AllocationCountingAvailable()) GTEST_SKIP() << "sanitizer build";
  testing::StartCountingAllocations();
  model.ForwardKinematics(q, &X_BK);
  testing::StopCountingAllocations();
  EXPECT_EQ(testing::AllocationCount(), 0u);
}

TEST(ChainTest, ZeroDofChainAndMissingLink) {
  const RobotModel& model = Armar3().model();
  const Chain c = Chain::Between(model, "GCP_L", Pose::Identity(), "GCP_L", Pose::Identity());
  EXPECT_EQ(c.dof(), 0);
  ChainWorkspace ws(c);
  EXPECT_TRUE(ChainForward(c, VecX(0), ws).isApprox(Pose::Identity()));
  try {
    Chain::Between(model, "GCP_L", Pose::Identity(), "Nope", Pose::Identity());
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no link named 'Nope'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("armar3.urdf"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bigrasp
