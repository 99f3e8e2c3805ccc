#include "grasp/hand_model.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"

namespace bigrasp {
namespace {

const RobotProfile& Armar3() {
  static const RobotProfile p = RobotProfile::Load(BIGRASP_SOURCE_DIR "/data/robots/armar3/armar3.json");
  return p;
}

// X_GK from the hand model must equal the full-robot FK expressed in the grasp frame, for random
// finger values (cross-check of the hand's own small FK, including mimic joints).
void ExpectMatchesRobotFk(const RobotProfile& profile, Side side) {
  const HandModel hand = HandModel::Build(profile, side);
  const RobotModel& model = profile.model();
  Rng rng(7);
  std::vector<Pose> X_GK;
  for (int trial = 0; trial < 20; ++trial) {
    VecX v(hand.num_finger_joints());
    for (int i = 0; i < v.size(); ++i) {
      const auto& fj = hand.finger_joints()[i];
      v[i] = rng.Uniform(std::min(fj.open, fj.closed), std::max(fj.open, fj.closed));
    }
    VecX q = profile.OpenHandsQ();
    hand.SetRobotQ(v, &q);
    const std::vector<Pose> X_BK = model.ForwardKinematics(q);
    const Pose X_BG = profile.X_BG(side, X_BK);
    hand.LinkPoses(v, &X_GK);
    for (int li = 0; li < hand.num_links(); ++li) {
      const Pose expected = X_BG.inverse() * X_BK[hand.links()[li].link];
      EXPECT_LT((expected.matrix() - X_GK[li].matrix()).norm(), 1e-12) << hand.links()[li].name;
    }
  }
}

TEST(HandModelTest, Armar3HandMatchesRobotFk) {
  ExpectMatchesRobotFk(Armar3(), Side::kLeft);
  ExpectMatchesRobotFk(Armar3(), Side::kRight);
}

TEST(HandModelTest, Pr2MimicGripperMatchesRobotFk) {
  const RobotProfile pr2 = RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/pr2.json");
  ExpectMatchesRobotFk(pr2, Side::kLeft);
  const HandModel hand = HandModel::Build(pr2, Side::kLeft);
  EXPECT_EQ(hand.num_finger_joints(), 1);
  // The one actuated joint drives the mimic joints of both fingers and tips.
  EXPECT_GE(hand.hand_joints().size(), 4u);
}

TEST(HandModelTest, YumiPrismaticGripperMatchesRobotFk) {
  const RobotProfile yumi = RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/yumi.json");
  ExpectMatchesRobotFk(yumi, Side::kRight);
  const HandModel hand = HandModel::Build(yumi, Side::kRight);
  EXPECT_TRUE(hand.finger_joints()[0].prismatic);
}

TEST(HandModelTest, Armar3StructureAndSamples) {
  const HandModel hand = HandModel::Build(Armar3(), Side::kLeft);
  EXPECT_EQ(hand.num_fingers(), 5);
  EXPECT_EQ(hand.num_finger_joints(), 10);
  for (int f = 0; f < 5; ++f) EXPECT_EQ(hand.finger(f).size(), 2u);
  int moving_with_mesh = 0;
  for (const HandLink& l : hand.links()) {
    if (l.parent >= 0 && l.mesh_K.NumTriangles() > 0) {
      ++moving_with_mesh;
      ASSERT_EQ(l.samples_K.size(), l.sample_normals_K.size());
      EXPECT_GT(l.samples_K.size(), 20u) << l.name;
      // Samples lie on the link's surface: within the bounding radius, unit normals.
      for (size_t s = 0; s < l.samples_K.size(); ++s) {
        EXPECT_LE(l.samples_K[s].norm(), l.bounding_radius + 1e-12);
        EXPECT_NEAR(l.sample_normals_K[s].norm(), 1.0, 1e-9);
      }
    }
    if (l.parent < 0) {
      EXPECT_EQ(l.moved_by, 0u) << l.name;
    }
  }
  EXPECT_EQ(moving_with_mesh, 10);  // two phalanges per finger
  // The distal phalanx of each finger is moved by both joints of its finger, the proximal by one.
  for (const HandLink& l : hand.links()) {
    if (l.name == "Index_L_J0") {
      EXPECT_EQ(__builtin_popcountll(l.moved_by), 1);
    }
    if (l.name == "Index_L_J1") {
      EXPECT_EQ(__builtin_popcountll(l.moved_by), 2);
    }
  }
  const TriangleMesh m = hand.MeshInG(hand.open());
  EXPECT_GT(m.NumTriangles(), 100u);
}

}  // namespace
}  // namespace bigrasp
