#include "kinematics/ik.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include "core/pose.h"
#include "kinematics/alloc_counter.h"
#include "kinematics/test_util.h"

namespace bigrasp {
namespace {

// Success rate required on random reachable targets (issue 2: >= 99.5%).
constexpr double kMinSuccessRate = 0.995;

struct IkStats {
  int solved = 0;
  int total = 0;
};

// Targets = FK of uniform random joints; start at mid-range; checks every reported solution
// independently with the full tree FK (not the chain's own FK).
IkStats RunRandomTargets(const RobotProfile& p, const Chain& chain, int n, uint64_t seed,
                         const std::function<Pose(const std::vector<Pose>&)>& X_AB_of_tree) {
  ChainWorkspace ws(chain);
  IkOptions opt;
  IkStats stats;
  for (int i = 0; i < n; ++i) {
    Rng target_rng = Rng::ForStream(seed, i);
    const Pose target = ChainForward(chain, RandomChainQ(chain, target_rng), ws);
    Rng rng = Rng::ForStream(seed + 1000, i);
    VecX q = chain.MidQ();
    const IkResult r = SolveIk(chain, target, opt, rng, ws, &q);
    ++stats.total;
    EXPECT_TRUE(chain.WithinLimits(q)) << "target " << i;  // always, solved or not
    if (!r.ok()) continue;
    ++stats.solved;
    VecX q_robot = p.OpenHandsQ();
    chain.ToRobotQ(q, &q_robot);
    const Pose X = X_AB_of_tree(p.model().ForwardKinematics(q_robot));
    EXPECT_LE(TranslationDistance(X, target), opt.tol_position * (1 + 1e-9)) << "target " << i;
    EXPECT_LE(RotationAngle(X, target), opt.tol_rotation * (1 + 1e-9)) << "target " << i;
    EXPECT_NEAR(r.position_error, TranslationDistance(X, target), 1e-12);
  }
  return stats;
}

TEST(IkTest, Armar3ArmsChainRandomReachableTargets) {
  const RobotProfile& p = testing::Armar3();
  const IkStats s = RunRandomTargets(p, p.ArmsChain(), 1000, 100, [&](const std::vector<Pose>& X_BK) {
    return p.X_BG(Side::kLeft, X_BK).inverse() * p.X_BG(Side::kRight, X_BK);
  });
  EXPECT_GE(s.solved, kMinSuccessRate * s.total) << s.solved << "/" << s.total;
}

TEST(IkTest, Armar3EachArmRandomReachableTargets) {
  const RobotProfile& p = testing::Armar3();
  const int coa = p.model().LinkIndex(p.center_of_arms_link());
  for (Side side : {Side::kLeft, Side::kRight}) {
    SCOPED_TRACE(SideName(side));
    const IkStats s = RunRandomTargets(p, p.ArmChain(side), 1000, 200 + static_cast<int>(side),
                                       [&](const std::vector<Pose>& X_BK) {
                                         return X_BK[coa].inverse() * p.X_BG(side, X_BK);
                                       });
    EXPECT_GE(s.solved, kMinSuccessRate * s.total) << s.solved << "/" << s.total;
  }
}

TEST(IkTest, Pr2AndYumiArmsChains) {
  BIGRASP_NEEDS_SHARED_DATA();
  for (const RobotProfile* p : {&testing::Pr2(), &testing::Yumi()}) {
    SCOPED_TRACE(p->name());
    const IkStats s = RunRandomTargets(*p, p->ArmsChain(), 200, 300, [&](const std::vector<Pose>& X_BK) {
      return p->X_BG(Side::kLeft, X_BK).inverse() * p->X_BG(Side::kRight, X_BK);
    });
    EXPECT_GE(s.solved, 0.98 * s.total) << s.solved << "/" << s.total;
  }
}

TEST(IkTest, DeterministicForAGivenSeed) {
  const Chain chain = testing::Armar3().ArmsChain();
  ChainWorkspace ws(chain);
  Rng target_rng(1);
  const Pose target = ChainForward(chain, RandomChainQ(chain, target_rng), ws);
  IkOptions opt;
  opt.use_start = false;  // random first attempt too
  VecX q1 = chain.MidQ(), q2 = chain.MidQ();
  Rng r1(42), r2(42);
  const IkResult a = SolveIk(chain, target, opt, r1, ws, &q1);
  const IkResult b = SolveIk(chain, target, opt, r2, ws, &q2);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(q1, q2);
}

TEST(IkTest, UnreachableTargetReportsNoConvergenceWithinLimits) {
  const Chain chain = testing::Armar3().ArmChain(Side::kLeft);
  ChainWorkspace ws(chain);
  Pose target = Pose::Identity();
  target.translation() = Vec3(0, 5.0, 0);  // 5 m away
  IkOptions opt;
  opt.max_iterations = 300;
  Rng rng(3);
  VecX q = chain.MidQ();
  const IkResult r = SolveIk(chain, target, opt, rng, ws, &q);
  EXPECT_EQ(r.status, IkStatus::kNoConvergence);
  EXPECT_EQ(r.iterations, 300);
  EXPECT_TRUE(chain.WithinLimits(q));
  EXPECT_GT(r.position_error, 4.0);
  VecX bad(3);
  EXPECT_EQ(SolveIk(chain, target, opt, rng, ws, &bad).status, IkStatus::kInvalidInput);
}

// max_attempts = 1 is a local solve: it never restarts (never draws from the Rng), and it follows
// exactly the same iterations as the unlimited solve until that one would restart, so it solves
// exactly the targets the unlimited solve solves in its first attempt, with the same q. Targets
// from random joints and a start at mid-range: far enough that some first attempts stall (required
// below, else the comparison would not exercise the limit).
TEST(IkTest, MaxAttemptsOneIsTheFirstAttemptOnly) {
  const Chain chain = testing::Armar3().ArmChain(Side::kLeft);
  ChainWorkspace ws(chain);
  IkOptions unlimited;
  IkOptions local = unlimited;
  local.max_attempts = 1;
  int restarted = 0, solved_locally = 0;
  for (int i = 0; i < 200; ++i) {
    SCOPED_TRACE(i);
    Rng target_rng = Rng::ForStream(7, i);
    const Pose target = ChainForward(chain, RandomChainQ(chain, target_rng), ws);
    VecX q_unlimited = chain.MidQ(), q_local = chain.MidQ();
    Rng rng_unlimited(11), rng_local(11), untouched(11);
    const IkResult a = SolveIk(chain, target, unlimited, rng_unlimited, ws, &q_unlimited);
    const IkResult b = SolveIk(chain, target, local, rng_local, ws, &q_local);
    EXPECT_EQ(b.attempts, 1);
    EXPECT_EQ(rng_local.NextU64(), untouched.NextU64());  // no restart drew a configuration
    EXPECT_TRUE(chain.WithinLimits(q_local));
    restarted += a.attempts > 1;
    solved_locally += b.ok();
    EXPECT_EQ(b.ok(), a.ok() && a.attempts == 1);
    if (a.attempts == 1) {
      EXPECT_EQ(b.iterations, a.iterations);
      EXPECT_EQ(q_local, q_unlimited);
    } else {
      EXPECT_EQ(b.status, IkStatus::kNoConvergence);
      EXPECT_LT(b.iterations, a.iterations);  // stopped where the unlimited solve restarted
    }
  }
  EXPECT_GT(restarted, 0);
  EXPECT_GT(solved_locally, 0);
}

TEST(IkTest, ZeroDofChain) {
  const Chain chain = Chain::Between(testing::Armar3().model(), "Hand_L_Base", Pose::Identity(), "GCP_L",
                                     Pose::Identity());
  ASSERT_EQ(chain.dof(), 0);
  ChainWorkspace ws(chain);
  Rng rng(1);
  VecX q(0);
  const Pose X = ChainForward(chain, q, ws);
  EXPECT_EQ(SolveIk(chain, X, IkOptions(), rng, ws, &q).status, IkStatus::kSolved);
  Pose off = X;
  off.translation().x() += 0.01;
  EXPECT_EQ(SolveIk(chain, off, IkOptions(), rng, ws, &q).status, IkStatus::kNoConvergence);
}

TEST(IkTest, SolveDoesNotAllocate) {
  const Chain chain = testing::Armar3().ArmsChain();
  ChainWorkspace ws(chain);
  std::vector<Pose> targets;
  Rng target_rng(8);
  for (int i = 0; i < 20; ++i) targets.push_back(ChainForward(chain, RandomChainQ(chain, target_rng), ws));
  const VecX mid = chain.MidQ();
  VecX q = mid;
  IkOptions opt;
  Rng rng(9);
  int solved = 0;
  if (!testing::AllocationCountingAvailable()) GTEST_SKIP() << "sanitizer build";
  testing::StartCountingAllocations();
  for (const Pose& t : targets) {
    q = mid;  // same size: no allocation
    solved += SolveIk(chain, t, opt, rng, ws, &q).ok();
  }
  testing::StopCountingAllocations();
  EXPECT_EQ(testing::AllocationCount(), 0u);
  EXPECT_GE(solved, 19);
}

}  // namespace
}  // namespace bigrasp
