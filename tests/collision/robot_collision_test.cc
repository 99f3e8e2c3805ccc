#include "collision/robot_collision.h"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "core/error.h"
#include "kinematics/robot_model.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {
namespace {

const std::string kArmar3 = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";

std::string Describe(const RobotModel& robot, const std::vector<CollisionPair>& pairs) {
  std::string s;
  for (const CollisionPair& p : pairs) s += robot.link(p.body_a).name + " x " + robot.link(p.body_b).name + "; ";
  return s;
}

TEST(RobotCollisionTest, Armar3ZeroConfigurationIsSelfCollisionFree) {
  const RobotProfile profile = RobotProfile::Load(kArmar3);
  const RobotCollisionModel model = RobotCollisionModel::FromProfile(profile);
  EXPECT_GT(model.num_colliding_links(), 10);
  RobotCollisionState state(model);
  state.SetConfiguration(profile.model().ZeroQ());
  EXPECT_FALSE(state.SelfCollision()) << Describe(profile.model(), state.SelfCollisionPairs());
  // The check is not vacuous: without the ignored pairs the touching neighbours collide, and every
  // such pair is one the profile ignores.
  const RobotCollisionModel unfiltered(profile.model(), {});
  RobotCollisionState raw(unfiltered);
  raw.SetConfiguration(profile.model().ZeroQ());
  const std::vector<CollisionPair> pairs = raw.SelfCollisionPairs();
  EXPECT_FALSE(pairs.empty());
  for (const CollisionPair& p : pairs)
    EXPECT_TRUE(profile.IsIgnoredPair(p.body_a, p.body_b)) << Describe(profile.model(), {p});
}

TEST(RobotCollisionTest, ObjectAtALinkCollidesAndFarAwayDoesNot) {
  const RobotProfile profile = RobotProfile::Load(kArmar3);
  const CollisionGeometry object = CollisionGeometry::Sphere(0.05);
  const RobotCollisionModel model = RobotCollisionModel::FromProfile(profile, &object);
  ASSERT_TRUE(model.has_object());
  RobotCollisionState state(model);
  const Pose X_WB = Pose::Identity();
  state.SetConfiguration(profile.model().ZeroQ(), X_WB);
  Pose X_WO = Pose::Identity();
  X_WO.translation() = Vec3(10, 10, 10);
  state.SetObjectPose(X_WO);
  EXPECT_FALSE(state.RobotObjectCollision());
  // Put the object at the centre of a collision shape of the left hand (or any link).
  const std::vector<Pose> X_BK = profile.model().ForwardKinematics(profile.model().ZeroQ());
  const auto& hand_links = profile.hand(Side::kLeft).link_indices;
  const CollisionWorld::Shape* target = nullptr;
  for (const auto& s : model.world().shapes()) {
    if (s.body == model.object_body()) continue;
    const bool in_hand = std::find(hand_links.begin(), hand_links.end(), s.body) != hand_links.end();
    if (!target || in_hand) target = &s;
    if (in_hand) break;
  }
  ASSERT_NE(target, nullptr);
  const Vec3 center_B = X_BK[target->body] * target->X_BG * target->geometry.local_bounds().center();
  X_WO.translation() = X_WB * center_B;
  state.SetObjectPose(X_WO);
  CollisionPair pair;
  EXPECT_TRUE(state.RobotObjectCollision(&pair));
  EXPECT_EQ(pair.body_b, model.object_body());
  EXPECT_THROW(state.SetConfiguration(VecX::Zero(2)), Error);
}

}  // namespace
}  // namespace bigrasp
