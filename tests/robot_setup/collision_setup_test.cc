#include "robot_setup/collision_setup.h"

#include <gtest/gtest.h>

#include "shared_data.h"
#include <tbb/global_control.h>

#include <algorithm>
#include <set>

#include "collision/robot_collision.h"
#include "core/rng.h"
#include "robot_setup/setup_test_util.h"
#include "robot_setup/srdf.h"

namespace bigrasp {
namespace {

using NamePair = std::pair<std::string, std::string>;
NamePair Sorted(std::string a, std::string b) { return a < b ? NamePair{a, b} : NamePair{b, a}; }

std::set<NamePair> Names(const RobotModel& m, const std::vector<std::pair<int, int>>& pairs) {
  std::set<NamePair> out;
  for (const auto& [a, b] : pairs) out.insert(Sorted(m.link(a).name, m.link(b).name));
  return out;
}

// Share of random configurations (uniform in the limits, fingers included) in which a profile's
// robot is free of self-collision. A seed the drafts do not use, so the check is out of sample.
double FreeShare(const RobotProfile& profile, int n, uint64_t seed) {
  const RobotCollisionModel model = RobotCollisionModel::FromProfile(profile);
  RobotCollisionState state(model);
  const RobotModel& m = profile.model();
  int free = 0;
  for (int i = 0; i < n; ++i) {
    Rng rng = Rng::ForStream(seed, i);
    VecX q(m.num_q());
    for (int e = 0; e < m.num_q(); ++e) q[e] = rng.Uniform(m.q_lower()[e], m.q_upper()[e]);
    state.SetConfiguration(q);
    free += !state.SelfCollision();
  }
  return double(free) / n;
}

TEST(CollisionSetupTest, AdjacentCrossesFixedJointsAndLinksWithoutGeometry) {
  const RobotModel m = RobotModel::LoadUrdf(testing::Armar3Urdf());
  const LinkGeometry g(m);
  const std::set<NamePair> adj = Names(m, AdjacentLinkPairs(m, g));
  // Forearm - palm: the wrist links between them have no geometry.
  EXPECT_TRUE(adj.count(Sorted("Underarm_L", "Hand_Palm_1_L")));
  // Palm - proximal finger link: joined by the fixed, geometry-less Pinky_L and a revolute joint.
  EXPECT_TRUE(adj.count(Sorted("Hand_Palm_1_L", "Pinky_L_J0")));
  // Upper arm - palm: the forearm (with geometry) is between them.
  EXPECT_FALSE(adj.count(Sorted("Upperarm_L", "Hand_Palm_1_L")));
  // Only links with geometry take part.
  for (const auto& [a, b] : AdjacentLinkPairs(m, g)) EXPECT_TRUE(g.has_geometry(a) && g.has_geometry(b));
}

TEST(CollisionSetupTest, Armar3DraftCoversTheHandWrittenSrdf) {
  // Without the SRDF as input, the computed pairs include every pair the generator wrote by hand.
  const RobotModel m = RobotModel::LoadUrdf(testing::Armar3Urdf());
  const LinkGeometry g(m);
  CollisionSetupOptions o;
  o.num_samples = testing::kTestSamples;
  const CollisionSetupResult r = ComputeDisabledPairs(m, g, {m.ZeroQ(), {}, {}, {}, {}}, o);
  std::set<NamePair> ours;
  for (const DisabledLinkPair& p : r.pairs) ours.insert(Sorted(m.link(p.link_a).name, m.link(p.link_b).name));
  const Srdf srdf = ReadSrdf(testing::Armar3Srdf());
  ASSERT_FALSE(srdf.disabled_pairs.empty());
  for (const SrdfDisabledPair& p : srdf.disabled_pairs) {
    EXPECT_TRUE(ours.count(Sorted(p.link1, p.link2))) << p.link1 << " - " << p.link2;
  }
}

TEST(CollisionSetupTest, DeterministicForAnyThreadCount) {
  BIGRASP_NEEDS_SHARED_DATA();
  const RobotModel m = RobotModel::LoadUrdf(testing::YumiUrdf());
  const LinkGeometry g(m);
  CollisionSetupOptions o;
  o.num_samples = 300;
  o.never_colliding = true;
  o.seed = 7;
  auto run = [&](int threads) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    return ComputeDisabledPairs(m, g, {m.ZeroQ(), {}, {}, {{m.QIndex("gripper_l_joint"), 0.025}}, {}}, o);
  };
  const CollisionSetupResult a = run(1), b = run(2);
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (size_t i = 0; i < a.pairs.size(); ++i) {
    EXPECT_EQ(a.pairs[i].link_a, b.pairs[i].link_a);
    EXPECT_EQ(a.pairs[i].link_b, b.pairs[i].link_b);
    EXPECT_EQ(a.pairs[i].reason, b.pairs[i].reason);
    EXPECT_EQ(a.pairs[i].collision_share, b.pairs[i].collision_share);
  }
  EXPECT_EQ(a.free_share_after, b.free_share_after);
  EXPECT_EQ(a.free_share_after_hands_open, b.free_share_after_hands_open);
  // Never pairs collided in no sample; pairs that did collide are not Never.
  for (const DisabledLinkPair& p : a.pairs) {
    if (p.reason == DisableReason::kNever) {
      EXPECT_EQ(p.collision_share, 0.0);
    }
  }
  EXPECT_GT(a.Count(DisableReason::kNever), 0);
}

TEST(CollisionSetupTest, YumiArmsStayCheckedAgainstEachOther) {
  BIGRASP_NEEDS_SHARED_DATA();
  // YuMi's zero configuration has the arms crossed in collision: MoveIt would disable those pairs
  // as Default. Pairs across the arms stay checked here.
  const testing::Draft& d = testing::DraftOf("yumi", testing::YumiUrdf());
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  const RobotModel& m = p.model();
  EXPECT_FALSE(d.result.collision.cross_arm_default.empty());
  const int lg = m.LinkIndex("gripper_l_base"), rg = m.LinkIndex("gripper_r_base");
  EXPECT_FALSE(p.IsIgnoredPair(lg, rg));
  // No ignored pair joins a left-arm link to a right-arm link.
  auto side = [&](int k) {
    for (int a = k; a >= 0; a = m.link(a).parent_link) {
      if (m.link(a).name == "yumi_link_1_l") return 0;
      if (m.link(a).name == "yumi_link_1_r") return 1;
    }
    return -1;
  };
  for (const auto& [a, b] : p.ignored_pairs()) {
    EXPECT_FALSE(side(a) >= 0 && side(b) >= 0 && side(a) != side(b)) << m.link(a).name << " - " << m.link(b).name;
  }
}

TEST(CollisionSetupTest, Pr2DraftIsSelfCollisionFreeAtDefaultAndMostlyWhenSampled) {
  BIGRASP_NEEDS_SHARED_DATA();
  const testing::Draft& d = testing::DraftOf("pr2", testing::Pr2Urdf());
  const RobotProfile drafted = RobotProfile::Load(d.profile_path);
  const RobotProfile by_hand = RobotProfile::Load(testing::Pr2TestProfile());  // parent/child pairs only
  {
    const RobotCollisionModel model = RobotCollisionModel::FromProfile(drafted);
    RobotCollisionState state(model);
    state.SetConfiguration(drafted.OpenHandsQ());
    EXPECT_FALSE(state.SelfCollision());
  }
  constexpr int kSamples = 400;
  constexpr uint64_t kHeldOutSeed = 12345;
  const double before = FreeShare(by_hand, kSamples, kHeldOutSeed);
  const double after = FreeShare(drafted, kSamples, kHeldOutSeed);
  std::cout << "PR2 self-collision-free random configurations: " << 100 * before << "% (parent/child pairs only) -> "
            << 100 * after << "% (drafted pairs)\n";
  // The issue: with parent/child pairs only, PR2's meshes overlap in every configuration.
  EXPECT_LT(before, 0.05);
  // With the drafted pairs most random configurations are free (the rest: arms really hitting
  // each other, the body or the head).
  EXPECT_GT(after, 0.5);
  // And the disabled pairs do not blind the arms to each other: no pair across the arms.
  const RobotModel& m = drafted.model();
  auto side = [&](int k) {
    for (int a = k; a >= 0; a = m.link(a).parent_link) {
      if (m.link(a).name == "l_shoulder_pan_link") return 0;
      if (m.link(a).name == "r_shoulder_pan_link") return 1;
    }
    return -1;
  };
  for (const auto& [a, b] : drafted.ignored_pairs()) {
    EXPECT_FALSE(side(a) >= 0 && side(b) >= 0 && side(a) != side(b)) << m.link(a).name << " - " << m.link(b).name;
  }
}

}  // namespace
}  // namespace bigrasp
