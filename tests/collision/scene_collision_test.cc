// The robot-object scene (collision/scene_collision.h), shared by the planner and the query:
// CollidingPairs agrees with InCollision in every mode, the modes nest (kHeld's pairs are kBodyOnly's
// minus the within-hand pairs, kBodyOnly's are kAll's minus the hand-object pairs), the pairs match an
// independent listing from the collision world's filters in another world frame (B, the object at
// X_BO), and a query allocates nothing of its own once the workspace exists.
#include "collision/scene_collision.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "collision/collision.h"
#include "collision/robot_collision.h"
#include "core/pose.h"
#include "core/rng.h"
#include "geometry/primitives.h"
#include "kinematics/alloc_counter.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {
namespace {

const RobotProfile& Profile() {
  static const RobotProfile p =
      RobotProfile::Load(std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json");
  return p;
}

// A 0.6 m bar (radius 3 cm) along O's x axis.
TriangleMesh Bar() {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  TriangleMesh out;
  out.Append(MakeCylinder(0.03, 0.6, 32), X);
  return out;
}

using NamePairs = std::set<std::pair<std::string, std::string>>;

NamePairs AsSet(const std::vector<SceneCollision::Pair>& pairs) {
  NamePairs s;
  for (const auto& p : pairs) s.insert({p.a, p.b});
  return s;
}

bool IsHandLink(int k) {
  for (Side side : {Side::kLeft, Side::kRight}) {
    const auto& links = Profile().hand(side).link_indices;
    if (std::find(links.begin(), links.end(), k) != links.end()) return true;
  }
  return false;
}

bool SameHand(int a, int b) {
  for (Side side : {Side::kLeft, Side::kRight}) {
    const auto& links = Profile().hand(side).link_indices;
    if (std::find(links.begin(), links.end(), a) != links.end() &&
        std::find(links.begin(), links.end(), b) != links.end())
      return true;
  }
  return false;
}

struct Sample {
  VecX q;
  Pose X_BO;
};

// Random configurations and object poses in front of the robot: some collide, some do not.
std::vector<Sample> Samples(int n, uint64_t seed) {
  const RobotModel& model = Profile().model();
  Rng rng(seed);
  std::vector<Sample> out;
  for (int i = 0; i < n; ++i) {
    VecX q = model.ZeroQ();
    for (int k = 0; k < model.num_q(); ++k) q[k] = 0.6 * rng.Normal();
    q = q.cwiseMax(model.q_lower()).cwiseMin(model.q_upper());
    const Pose X_BO = PoseFromXyzRpy(Vec3(rng.Uniform(0.0, 0.7), rng.Uniform(-0.4, 0.4), rng.Uniform(0.6, 1.4)),
                                     Vec3(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-3, 3)));
    out.push_back({q, X_BO});
  }
  return out;
}

TEST(SceneCollisionTest, PairsAgreeWithInCollisionAndTheModesNest) {
  const RobotModel& model = Profile().model();
  const SceneCollision scene(Profile(), Bar());
  SceneCollisionWorkspace ws(scene);
  int colliding = 0, free_count = 0, hand_object = 0, within_hand = 0;
  for (const Sample& s : Samples(80, 31)) {
    const Pose X_OB = s.X_BO.inverse();
    NamePairs by_mode[3];
    for (SceneCollision::Mode mode : {SceneCollision::kAll, SceneCollision::kBodyOnly, SceneCollision::kHeld}) {
      const std::vector<SceneCollision::Pair> pairs = scene.CollidingPairs(s.q, {}, X_OB, mode, ws);
      EXPECT_EQ(!pairs.empty(), scene.InCollision(s.q, X_OB, mode, ws)) << mode;
      // Each pair once, object pairs first, each list in ascending link index order.
      EXPECT_EQ(AsSet(pairs).size(), pairs.size());
      for (size_t i = 1; i < pairs.size(); ++i) {
        const bool obj_prev = pairs[i - 1].b == "object", obj = pairs[i].b == "object";
        EXPECT_TRUE(obj_prev || !obj) << "object pair after a self pair";
        if (obj_prev == obj) {
          const auto key = [&](const SceneCollision::Pair& p) {
            return std::make_pair(model.LinkIndex(p.a), obj ? -1 : model.LinkIndex(p.b));
          };
          EXPECT_LT(key(pairs[i - 1]), key(pairs[i]));
        }
      }
      for (const auto& p : pairs) {
        ASSERT_GE(model.LinkIndex(p.a), 0) << p.a;
        if (p.b != "object") {
          EXPECT_LT(model.LinkIndex(p.a), model.LinkIndex(p.b));
        }
      }
      by_mode[mode] = AsSet(pairs);
    }
    // kBodyOnly = kAll without the hand links vs the object; kHeld = kBodyOnly without the pairs
    // of two links of one hand.
    NamePairs body_only, held;
    for (const auto& [a, b] : by_mode[SceneCollision::kAll]) {
      const bool object = b == "object";
      if (object && IsHandLink(model.LinkIndex(a))) {
        ++hand_object;
        continue;
      }
      body_only.insert({a, b});
      if (!object && SameHand(model.LinkIndex(a), model.LinkIndex(b))) {
        ++within_hand;
        continue;
      }
      held.insert({a, b});
    }
    EXPECT_EQ(by_mode[SceneCollision::kBodyOnly], body_only);
    EXPECT_EQ(by_mode[SceneCollision::kHeld], held);
    (by_mode[SceneCollision::kAll].empty() ? free_count : colliding)++;
  }
  EXPECT_GT(colliding, 0) << "no colliding sample: the comparison shows nothing";
  EXPECT_GT(free_count, 0) << "no free sample: the comparison shows nothing";
  EXPECT_GT(hand_object, 0) << "no hand-object pair: kBodyOnly is not exercised";
}

TEST(SceneCollisionTest, HeldPairsMatchAnIndependentListingInTheBaseFrame) {
  // The reference poses the robot at B = identity and the object at X_BO (the scene works in O) and
  // lists the pairs from the collision world state's raw filters, not from the scene's code.
  const RobotModel& model = Profile().model();
  const TriangleMesh bar = Bar();
  const SceneCollision scene(Profile(), bar);
  SceneCollisionWorkspace ws(scene);
  const CollisionGeometry object = CollisionGeometry::FromMesh(bar);
  const RobotCollisionModel reference = RobotCollisionModel::FromProfile(Profile(), &object, /*separate_hands=*/true);
  int compared = 0;
  for (const Sample& s : Samples(60, 7)) {
    std::vector<Pose> X_B_body = model.ForwardKinematics(s.q);
    X_B_body.resize(reference.world().num_bodies(), Pose::Identity());
    X_B_body[reference.object_body()] = s.X_BO;
    CollisionWorldState state(reference.world());
    state.SetPoses(X_B_body);
    constexpr int kR = RobotCollisionModel::kRobotGroup, kH = RobotCollisionModel::kHandGroup,
                  kH2 = RobotCollisionModel::kSecondHandGroup, kO = RobotCollisionModel::kObjectGroup;
    NamePairs expected;
    for (const CollisionPair& c : state.AllCollisions(CollisionFilter::Between(kR, kO)))
      expected.insert({model.link(std::min(c.body_a, c.body_b)).name, "object"});
    for (const CollisionFilter& f : {CollisionFilter::SelfCollision(kR), CollisionFilter::Between(kR, kH),
                                     CollisionFilter::Between(kR, kH2), CollisionFilter::Between(kH, kH2)})
      for (const CollisionPair& c : state.AllCollisions(f))
        expected.insert({model.link(std::min(c.body_a, c.body_b)).name, model.link(std::max(c.body_a, c.body_b)).name});
    EXPECT_EQ(AsSet(scene.CollidingPairs(s.q, {}, s.X_BO.inverse(), SceneCollision::kHeld, ws)), expected);
    compared += expected.empty() ? 0 : 1;
  }
  EXPECT_GT(compared, 0);
}

TEST(SceneCollisionTest, QueriesAllocateNothingOfTheirOwn) {
  // The workspace holds the FK buffer and the world state, so posing the scene and the broad phase
  // allocate nothing; a query whose shapes' boxes overlap runs FCL's narrow phase, which allocates
  // inside FCL, not in this code.
  const SceneCollision scene(Profile(), Bar());
  SceneCollisionWorkspace ws(scene);
  const VecX q_open = Profile().OpenHandsQ();
  const Pose X_OB_far = PoseFromXyzRpy(Vec3(0, 0, 10), Vec3::Zero());  // the object far above the robot
  ASSERT_FALSE(scene.InCollision(q_open, X_OB_far, SceneCollision::kAll, ws));
  if (!testing::AllocationCountingAvailable()) GTEST_SKIP() << "sanitizer build";
  testing::StartCountingAllocations();
  bool any = false;
  for (SceneCollision::Mode mode : {SceneCollision::kAll, SceneCollision::kBodyOnly, SceneCollision::kHeld}) {
    any = any || scene.InCollision(q_open, X_OB_far, mode, ws);
    any = any || scene.InCollision(q_open, JointOverrides{}, X_OB_far, mode, ws);
    any = any || !scene.CollidingPairs(q_open, {}, X_OB_far, mode, ws).empty();
  }
  testing::StopCountingAllocations();
  EXPECT_EQ(testing::AllocationCount(), 0u);
  EXPECT_FALSE(any);
  // The counter works: a colliding configuration's narrow phase allocates (inside FCL).
  const std::vector<Sample> samples = Samples(20, 11);
  testing::StartCountingAllocations();
  int hits = 0;
  for (const Sample& s : samples) hits += scene.InCollision(s.q, s.X_BO.inverse(), SceneCollision::kAll, ws);
  testing::StopCountingAllocations();
  EXPECT_GT(hits, 0);
  EXPECT_GT(testing::AllocationCount(), 0u);
}

}  // namespace
}  // namespace bigrasp
