#include "grasp/hand_model.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <algorithm>
#include <map>

#include "core/error.h"
#include "core/rng.h"
#include "data/test_robots.h"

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
    JointOverrides overrides;
    hand.SetRobotJoints(hand.JointValues(v), &q, &overrides);
    EXPECT_TRUE(overrides.empty()) << "coupled values need no override";
    const std::vector<Pose> X_BK = model.ForwardKinematics(q);
    const Pose X_BG = profile.X_BG(side, X_BK);
    hand.LinkPosesAtFingers(v, &X_GK);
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
  BIGRASP_NEEDS_SHARED_DATA();
  const RobotProfile pr2 = RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/pr2.json");
  ExpectMatchesRobotFk(pr2, Side::kLeft);
  const HandModel hand = HandModel::Build(pr2, Side::kLeft);
  EXPECT_EQ(hand.num_finger_joints(), 1);
  // The one actuated joint drives the mimic joints of both fingers and tips.
  EXPECT_GE(hand.hand_joints().size(), 4u);
}

TEST(HandModelTest, YumiPrismaticGripperMatchesRobotFk) {
  BIGRASP_NEEDS_SHARED_DATA();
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
  const TriangleMesh m = hand.MeshInG(hand.JointValues(hand.open()));
  EXPECT_GT(m.NumTriangles(), 100u);
}

// The fast closing's culling relies on these exactly (hand_closing.cc): spheres hold their samples
// (and the mesh), cones hold their normals, and the speed bound holds for the path of every mesh
// vertex (path length summed over 64 sub-steps of random finger motions).
void ExpectCullingBoundsHold(const RobotProfile& profile, Side side) {
  const HandModel hand = HandModel::Build(profile, side);
  Rng rng(11);
  int bounded_links = 0;
  for (const HandLink& link : hand.links()) {
    if (link.parent < 0 || link.samples_K.empty()) continue;
    const double eps = 1e-12;
    int next_sample = 0, next_group = 0;
    for (const HandLink::SampleCluster& cl : link.sample_clusters) {
      ASSERT_EQ(cl.begin, next_group) << link.name;
      for (int g = cl.begin; g < cl.end; ++g) {
        const HandLink::SampleGroup& sg = link.sample_groups[g];
        ASSERT_EQ(sg.begin, next_sample) << link.name;
        for (int k = sg.begin; k < sg.end; ++k) {
          const Vec3& q = link.samples_K[k];
          const Vec3& n = link.sample_normals_K[k];
          EXPECT_LE((q - sg.centre_K).norm(), sg.radius + eps) << link.name;
          EXPECT_LE((q - cl.centre_K).norm(), cl.radius + eps) << link.name;
          EXPECT_LE((q - link.sample_centre_K).norm(), link.sample_radius + eps) << link.name;
          EXPECT_GE(n.dot(sg.normal_K), sg.cone_cos - eps) << link.name;
          EXPECT_GE(n.dot(cl.normal_K), cl.cone_cos - eps) << link.name;
          EXPECT_NEAR(sg.cone_cos * sg.cone_cos + sg.cone_sin * sg.cone_sin, 1.0, 1e-9);
        }
        next_sample = sg.end;
      }
      next_group = cl.end;
    }
    EXPECT_EQ(next_sample, static_cast<int>(link.samples_K.size())) << link.name;
    EXPECT_EQ(next_group, static_cast<int>(link.sample_groups.size())) << link.name;
    const TriangleMesh& m = link.mesh_K;
    for (const Vec3& v : m.vertices) EXPECT_LE((v - link.sample_centre_K).norm(), link.sample_radius + eps);
    for (size_t t = 0; t < m.NumTriangles(); ++t) {
      bool held = false;
      for (const HandLink::MeshSphere& ms : link.mesh_spheres) {
        bool all = true;
        for (int k = 0; k < 3; ++k) all = all && (m.Corner(t, k) - ms.centre_K).norm() <= ms.radius + eps;
        held = held || all;
      }
      EXPECT_TRUE(held) << link.name << " triangle " << t;
    }
    if (!link.speed_bounded) continue;
    ++bounded_links;
  }
  EXPECT_GT(bounded_links, 0);
  constexpr int kSub = 64;
  std::vector<std::vector<Pose>> X_GK(kSub + 1);
  for (int trial = 0; trial < 100; ++trial) {
    VecX v0(hand.num_finger_joints()), dv(hand.num_finger_joints());
    for (int i = 0; i < v0.size(); ++i) {
      const auto& fj = hand.finger_joints()[i];
      v0[i] = rng.Uniform(std::min(fj.open, fj.closed), std::max(fj.open, fj.closed));
      dv[i] = rng.Uniform(-0.3, 0.3);
    }
    for (int k = 0; k <= kSub; ++k) hand.LinkPosesAtFingers(v0 + dv * (double(k) / kSub), &X_GK[k]);
    for (int li = 0; li < hand.num_links(); ++li) {
      const HandLink& link = hand.links()[li];
      if (link.parent < 0 || !link.speed_bounded) continue;
      for (const Vec3& p : link.mesh_K.vertices) {
        double bound = 0.0;
        for (const HandLink::SpeedTerm& e : link.speed_bound) bound += (e.a * p.norm() + e.b) * std::abs(dv[e.driver]);
        double path = 0.0;
        for (int k = 0; k < kSub; ++k) path += (X_GK[k + 1][li] * p - X_GK[k][li] * p).norm();
        EXPECT_LE(path, bound + 1e-12) << link.name;
      }
    }
  }
}

// The speed bound also holds while some hand joints are stopped (adaptive closing): a stopped joint
// contributes nothing, the moving ones move at their FingerDrive rates.
void ExpectSpeedBoundHoldsWithStoppedJoints(const HandModel& hand) {
  Rng rng(5);
  const FingerDrive drive = hand.drive();
  constexpr int kSub = 64;
  std::vector<std::vector<Pose>> X_GK(kSub + 1);
  int checked = 0;
  for (int trial = 0; trial < 100; ++trial) {
    DriveState st;
    drive.Start(&st);
    for (int i = 0; i < st.v.size(); ++i) {
      const auto& fj = hand.finger_joints()[i];
      st.v[i] = rng.Uniform(std::min(fj.open, fj.closed), std::max(fj.open, fj.closed));
    }
    drive.Evaluate(st, st.v, &st.q);
    for (int h = 0; h < hand.num_hand_joints(); ++h)
      if (rng.Uniform() < 0.4) st.stopped |= uint64_t{1} << h;
    drive.UpdateActive(&st);
    VecX dv(hand.num_finger_joints());
    for (int i = 0; i < dv.size(); ++i) dv[i] = rng.Uniform(-0.3, 0.3);
    const uint64_t moving = drive.MovingJoints(st);
    VecX q;
    for (int k = 0; k <= kSub; ++k) {
      drive.Evaluate(st, st.v + dv * (double(k) / kSub), &q);
      hand.LinkPoses(q, &X_GK[k]);
    }
    for (int li = 0; li < hand.num_links(); ++li) {
      const HandLink& link = hand.links()[li];
      if (link.parent < 0 || !link.speed_bounded) continue;
      for (const Vec3& p : link.mesh_K.vertices) {
        double bound = 0.0;
        for (const HandLink::SpeedTerm& e : link.speed_bound) {
          if ((moving >> e.hand_joint) & 1) bound += (e.a * p.norm() + e.b) * std::abs(dv[e.driver]);
        }
        double path = 0.0;
        for (int k = 0; k < kSub; ++k) path += (X_GK[k + 1][li] * p - X_GK[k][li] * p).norm();
        EXPECT_LE(path, bound + 1e-12) << link.name;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

TEST(HandModelTest, SpeedBoundHoldsWithStoppedJoints) {
  BIGRASP_NEEDS_SHARED_DATA();
  ExpectSpeedBoundHoldsWithStoppedJoints(HandModel::Build(Armar3(), Side::kLeft));
  ExpectSpeedBoundHoldsWithStoppedJoints(
      HandModel::Build(RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/pr2.json"), Side::kLeft));
  const std::string dir = ::testing::TempDir() + "/hand_model_test_robots";
  ExpectSpeedBoundHoldsWithStoppedJoints(HandModel::Build(
      RobotProfile::Load(testing::WriteTestRobot(dir, testing::TestHand::kUnderactuated3)), Side::kRight));
}

// Decoupled hand joint values (what an adaptive closing stores): SetRobotJoints + robot FK with
// the overrides poses every hand link as the hand's own FK of the same values. This is what makes
// FK of a stored grasp's joints reproduce its contacts.
void ExpectDecoupledValuesMatchRobotFk(const RobotProfile& profile, Side side) {
  const HandModel hand = HandModel::Build(profile, side);
  const RobotModel& model = profile.model();
  Rng rng(9);
  std::vector<Pose> X_GK;
  int overridden = 0;
  for (int trial = 0; trial < 20; ++trial) {
    VecX q_hand(hand.num_hand_joints());
    for (int h = 0; h < q_hand.size(); ++h) {
      const HandJoint& hj = hand.hand_joints()[h];
      const auto& fj = hand.finger_joints()[hj.driver];
      q_hand[h] = hj.multiplier * rng.Uniform(std::min(fj.open, fj.closed), std::max(fj.open, fj.closed)) + hj.offset;
    }
    VecX q = profile.OpenHandsQ();
    JointOverrides overrides;
    hand.SetRobotJoints(q_hand, &q, &overrides);
    overridden += static_cast<int>(overrides.size());
    const std::vector<Pose> X_BK = model.ForwardKinematics(q, overrides);
    const Pose X_BG = profile.X_BG(side, X_BK);
    hand.LinkPoses(q_hand, &X_GK);
    for (int li = 0; li < hand.num_links(); ++li) {
      const Pose expected = X_BG.inverse() * X_BK[hand.links()[li].link];
      EXPECT_LT((expected.matrix() - X_GK[li].matrix()).norm(), 1e-12) << hand.links()[li].name;
    }
    // The named values (as a database stores them) give the same q and overrides back.
    std::map<std::string, double> named;
    for (int h = 0; h < q_hand.size(); ++h) named[hand.hand_joints()[h].name] = q_hand[h];
    VecX q2 = profile.OpenHandsQ();
    JointOverrides o2;
    model.SplitJointValues(named, &q2, &o2);
    const std::vector<Pose> X_BK2 = model.ForwardKinematics(q2, o2);
    for (int li = 0; li < hand.num_links(); ++li) {
      const int k = hand.links()[li].link;
      EXPECT_LT((X_BK2[k].matrix() - X_BK[k].matrix()).norm(), 1e-12) << hand.links()[li].name;
    }
  }
  const bool has_mimic = std::any_of(hand.hand_joints().begin(), hand.hand_joints().end(),
                                     [](const HandJoint& hj) { return hj.mimic; });
  if (has_mimic) {
    EXPECT_GT(overridden, 0);
  }
}

TEST(HandModelTest, DecoupledJointValuesMatchRobotFk) {
  BIGRASP_NEEDS_SHARED_DATA();
  ExpectDecoupledValuesMatchRobotFk(RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/pr2.json"),
                                    Side::kLeft);
  ExpectDecoupledValuesMatchRobotFk(RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/yumi.json"),
                                    Side::kRight);
  const std::string dir = ::testing::TempDir() + "/hand_model_test_robots";
  ExpectDecoupledValuesMatchRobotFk(
      RobotProfile::Load(testing::WriteTestRobot(dir, testing::TestHand::kUnderactuated3)), Side::kLeft);
  ExpectDecoupledValuesMatchRobotFk(Armar3(), Side::kLeft);
}

TEST(HandModelTest, GeneratedCoupledHandsStructure) {
  const std::string dir = ::testing::TempDir() + "/hand_model_test_robots";
  const RobotProfile under = RobotProfile::Load(testing::WriteTestRobot(dir, testing::TestHand::kUnderactuated3));
  ExpectMatchesRobotFk(under, Side::kLeft);
  const HandModel h = HandModel::Build(under, Side::kLeft);
  EXPECT_EQ(h.num_finger_joints(), 1);
  EXPECT_EQ(h.num_hand_joints(), 9);
  EXPECT_EQ(h.coupling(0), FingerCoupling::kAdaptive);
  // Adaptive: a distal phalanx stops its own joint and those between it and the palm only.
  const FingerDrive drive = h.drive();
  for (int li = 0; li < h.num_links(); ++li) {
    const HandLink& l = h.links()[li];
    if (l.parent < 0) continue;
    EXPECT_EQ(drive.StopJoints(li), l.path_joints) << l.name;
    EXPECT_EQ(__builtin_popcountll(l.path_joints), l.name.back() - '0' + 1) << l.name;
  }
  const RobotProfile rigid =
      RobotProfile::Load(testing::WriteTestRobot(dir, testing::TestHand::kUnderactuated3, /*rigid=*/true));
  const HandModel hr = HandModel::Build(rigid, Side::kLeft);
  EXPECT_EQ(hr.coupling(0), FingerCoupling::kRigid);
  const uint64_t all = (uint64_t{1} << 9) - 1;
  for (int li = 0; li < hr.num_links(); ++li) {
    if (hr.links()[li].parent >= 0) {
      EXPECT_EQ(hr.drive().StopJoints(li), all) << hr.links()[li].name;
    }
  }
  const RobotProfile jaw = RobotProfile::Load(testing::WriteTestRobot(dir, testing::TestHand::kParallelJaw));
  ExpectMatchesRobotFk(jaw, Side::kRight);
  EXPECT_EQ(HandModel::Build(jaw, Side::kRight).num_hand_joints(), 2);
}

TEST(HandModelTest, CullingBoundsHoldArmar3) {
  ExpectCullingBoundsHold(Armar3(), Side::kLeft);
  ExpectCullingBoundsHold(Armar3(), Side::kRight);
}

TEST(HandModelTest, CullingBoundsHoldPr2MimicGripper) {
  BIGRASP_NEEDS_SHARED_DATA();
  ExpectCullingBoundsHold(RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/pr2.json"), Side::kLeft);
}

}  // namespace
}  // namespace bigrasp
