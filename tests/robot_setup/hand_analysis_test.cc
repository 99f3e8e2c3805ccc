#include "robot_setup/hand_analysis.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/pose.h"
#include "robot_setup/arm_finder.h"
#include "robot_setup/setup_test_util.h"

namespace bigrasp {
namespace {

// Angle between two axes (rad); `sign_free`: of the lines.
double AxisAngle(const Vec3& a, const Vec3& b, bool sign_free = false) {
  const double c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(sign_free ? std::abs(c) : c, -1.0, 1.0));
}
constexpr double kDeg = M_PI / 180.0;

struct Analysed {
  RobotModel model;
  LinkGeometry geometry;
  HandGuess hand;
};

Analysed AnalyseLeft(const std::string& urdf, const std::string& left_root) {
  RobotModel m = RobotModel::LoadUrdf(urdf);
  LinkGeometry g(m);
  const ArmSearch s = FindArmCandidates(m);
  const ArmCandidate* arm = nullptr;
  for (const ArmCandidate& c : s.arms) {
    if (m.link(c.root_link).name == left_root) arm = &c;
  }
  EXPECT_NE(arm, nullptr);
  HandGuess h = AnalyseHand(m, g, arm->tip_link, m.ZeroQ());
  return {std::move(m), std::move(g), std::move(h)};
}

std::set<std::string> LinkNames(const RobotModel& m, const std::vector<int>& links) {
  std::set<std::string> out;
  for (int k : links) out.insert(m.link(k).name);
  return out;
}

VecX OpenQ(const RobotModel& m, const HandGuess& h, double t = 0.0) {
  VecX q = m.ZeroQ();
  for (const FingerGuess& f : h.fingers) {
    for (size_t i = 0; i < f.joints.size(); ++i) {
      q[m.joint(f.joints[i]).q_index] = f.open[i] + t * (f.closed[i] - f.open[i]);
    }
  }
  return q;
}

// Fingertip points in T.
std::vector<Vec3> TipsT(const Analysed& a, const VecX& q) {
  const auto X_BK = a.model.ForwardKinematics(q);
  std::vector<Vec3> out;
  for (int k : a.hand.fingertip_links) {
    out.push_back(X_BK[a.hand.tip_link].inverse() * (X_BK[k] * a.geometry.center_K(k)));
  }
  return out;
}

// Checks of a two-jaw gripper's grasp frame by geometry: the grasp point lies between the open
// fingertips, z points from the palm toward them, y is orthogonal to the jaws' closing motion, and
// a ball of max_grasp_radius fits between the open jaws.
void CheckGripperFrame(const Analysed& a) {
  const HandGuess& h = a.hand;
  ASSERT_EQ(h.fingertip_links.size(), 2u);
  const std::vector<Vec3> open = TipsT(a, OpenQ(a.model, h, 0.0));
  const std::vector<Vec3> closed = TipsT(a, OpenQ(a.model, h, 1.0));
  const Vec3 g = h.X_TG.translation();
  const Vec3 seg = open[1] - open[0];
  const double s = (g - open[0]).dot(seg) / seg.squaredNorm();
  EXPECT_GT(s, 0.25);  // between the jaws, not beside one of them
  EXPECT_LT(s, 0.75);
  const Vec3 on_segment = open[0] + s * seg;
  // Off the line between the open tips by less than a quarter of the opening: in the grip.
  EXPECT_LT((g - on_segment).norm(), 0.25 * seg.norm());
  const Vec3 z = h.X_TG.linear().col(2), y = h.X_TG.linear().col(1);
  EXPECT_LT(AxisAngle(z, 0.5 * (open[0] + open[1]) - h.p_TP), 10 * kDeg);
  for (int i = 0; i < 2; ++i) EXPECT_LT(std::abs(y.dot((open[i] - closed[i]).normalized())), std::sin(5 * kDeg));
  // The ball of max_grasp_radius at the grasp point is narrower than the open jaws' gap.
  EXPECT_LT(2 * h.max_grasp_radius, seg.norm());
  EXPECT_GT(h.max_grasp_radius, 0.0);
}

TEST(HandAnalysisTest, Pr2GripperOneFingerMimicsFollow) {
  BIGRASP_NEEDS_SHARED_DATA();
  const Analysed a = AnalyseLeft(testing::Pr2Urdf(), "l_shoulder_pan_link");
  const HandGuess& h = a.hand;
  EXPECT_TRUE(h.problems.empty()) << h.problems.front();
  ASSERT_EQ(h.fingers.size(), 1u);
  const FingerGuess& f = h.fingers[0];
  ASSERT_EQ(f.joints.size(), 1u);
  EXPECT_EQ(a.model.joint(f.joints[0]).name, "l_gripper_l_finger_joint");
  EXPECT_TRUE(f.certain);
  EXPECT_DOUBLE_EQ(f.open[0], 0.548);  // the limit that opens the jaws
  EXPECT_DOUBLE_EQ(f.closed[0], 0.0);
  EXPECT_EQ(h.mimic_joints.size(), 5u);
  // Palm + moving links with geometry: the hand-written test profile's list.
  EXPECT_EQ(LinkNames(a.model, h.links),
            (std::set<std::string>{"l_gripper_palm_link", "l_gripper_l_finger_link", "l_gripper_r_finger_link",
                                   "l_gripper_l_finger_tip_link", "l_gripper_r_finger_tip_link"}));
  CheckGripperFrame(a);
  // The test profile's frame (tool frame, z = tool x, y = tool z): same axes (y up to sign).
  const RobotProfile ref = RobotProfile::Load(testing::Pr2TestProfile());
  const auto X_BK = a.model.ForwardKinematics(a.model.ZeroQ());
  const Pose X_BG = X_BK[h.tip_link] * h.X_TG;
  const Pose X_BG_ref = ref.X_BG(Side::kLeft, ref.model().ZeroQ());
  EXPECT_LT(AxisAngle(X_BG.linear().col(2), X_BG_ref.linear().col(2)), 5 * kDeg);
  EXPECT_LT(AxisAngle(X_BG.linear().col(1), X_BG_ref.linear().col(1), true), 5 * kDeg);
}

TEST(HandAnalysisTest, YumiPrismaticJaws) {
  BIGRASP_NEEDS_SHARED_DATA();
  const Analysed a = AnalyseLeft(testing::YumiUrdf(), "yumi_link_1_l");
  const HandGuess& h = a.hand;
  EXPECT_TRUE(h.problems.empty()) << h.problems.front();
  ASSERT_EQ(h.fingers.size(), 1u);
  EXPECT_EQ(a.model.joint(h.fingers[0].joints[0]).name, "gripper_l_joint");
  EXPECT_DOUBLE_EQ(h.fingers[0].open[0], 0.025);
  EXPECT_DOUBLE_EQ(h.fingers[0].closed[0], 0.0);
  EXPECT_EQ(LinkNames(a.model, h.links),
            (std::set<std::string>{"gripper_l_base", "gripper_l_finger_r", "gripper_l_finger_l"}));
  CheckGripperFrame(a);
  // z along the gripper base's z, like the test profile's frame.
  EXPECT_LT(AxisAngle(h.X_TG.linear().col(2), Vec3::UnitZ()), 5 * kDeg);
}

TEST(HandAnalysisTest, Armar3FiveFingersMatchTheHandWrittenProfile) {
  const RobotProfile ref = RobotProfile::Load(testing::Armar3Profile());
  for (Side side : {Side::kLeft, Side::kRight}) {
    const Analysed a = AnalyseLeft(testing::Armar3Urdf(), side == Side::kLeft ? "Left_Arm_Base" : "Right_Arm_Base");
    const HandGuess& h = a.hand;
    EXPECT_TRUE(h.problems.empty()) << h.problems.front();
    const HandSpec& hs = ref.hand(side);
    // Same finger joint groups.
    std::set<std::vector<std::string>> ours, theirs;
    for (const FingerGuess& f : h.fingers) {
      std::vector<std::string> names;
      for (int j : f.joints) names.push_back(a.model.joint(j).name);
      ours.insert(names);
      // Open = straight (0), closed = the upper limit (pi; the hand-written profile stops at 1.6).
      for (size_t i = 0; i < f.joints.size(); ++i) {
        EXPECT_EQ(f.open[i], 0.0) << names[i];
        EXPECT_DOUBLE_EQ(f.closed[i], M_PI) << names[i];
      }
    }
    for (const FingerSpec& f : hs.fingers) theirs.insert(f.joints);
    EXPECT_EQ(ours, theirs);
    EXPECT_EQ(LinkNames(a.model, h.links), std::set<std::string>(hs.links.begin(), hs.links.end()));
    // Grasp frame vs the published GCP, both at zero in B: within 1 cm and 10 deg.
    const auto X_BK = a.model.ForwardKinematics(a.model.ZeroQ());
    const Pose X_BG = X_BK[h.tip_link] * h.X_TG;
    const Pose X_BG_ref = ref.X_BG(side, ref.model().ZeroQ());
    EXPECT_LT(TranslationDistance(X_BG, X_BG_ref), 0.01) << SideName(side);
    EXPECT_LT(RotationAngle(X_BG, X_BG_ref), 10 * kDeg) << SideName(side);
    // The documented aperture of the hand-written profile (diameters up to about 0.10 m fit).
    EXPECT_GT(h.max_grasp_radius, 0.04);
    EXPECT_LT(h.max_grasp_radius, 0.08);
  }
}

TEST(HandAnalysisTest, UnclassifiableAndMissingFingers) {
  const auto dir = testing::TempDir("hand_analysis_toy");
  // Jaws that roll about their own length axis: their tips do not move toward anything.
  testing::WriteText(dir / "roll.urdf", testing::ToyUrdf({{"l_", 0, 0.2, 1, 7, "continuous"}, {"r_", 0, -0.2}}));
  const RobotModel m = RobotModel::LoadUrdf((dir / "roll.urdf").string());
  const LinkGeometry g(m);
  const HandGuess h = AnalyseHand(m, g, m.LinkIndex("l_palm"), m.ZeroQ());
  ASSERT_EQ(h.fingers.size(), 1u);
  EXPECT_FALSE(h.fingers[0].certain);
  // The jaws roll about the approach axis, so they give no wrap axis either.
  ASSERT_EQ(h.problems.size(), 2u);
  EXPECT_NE(h.problems[0].find("cannot tell open from closed"), std::string::npos) << h.problems[0];
  EXPECT_NE(h.problems[1].find("no wrap axis orthogonal to z"), std::string::npos) << h.problems[1];
  // The prismatic toy jaws open at their upper limit (they move apart along y).
  const HandGuess r = AnalyseHand(m, g, m.LinkIndex("r_palm"), m.ZeroQ());
  EXPECT_TRUE(r.problems.empty()) << r.problems.front();
  ASSERT_EQ(r.fingers.size(), 1u);
  EXPECT_EQ(r.fingers[0].open[0], 0.03);
  EXPECT_EQ(r.fingers[0].closed[0], 0.0);
  // A "hand" without moving joints is palm-only: its grasp frame sits on the thinnest face of its
  // geometry (the 0.04 x 0.01 x 0.02 jaw box: its y face), facing the point given.
  const int jaw = m.LinkIndex("l_jaw_a");
  const Vec3 facing_B = m.ForwardKinematics(m.ZeroQ())[jaw] * Vec3(0.02, -1.0, 0.0);
  const HandGuess none = AnalyseHand(m, g, jaw, m.ZeroQ(), facing_B);
  EXPECT_TRUE(none.problems.empty()) << none.problems.front();
  EXPECT_TRUE(none.palm_only);
  EXPECT_TRUE(none.fingers.empty());
  EXPECT_NEAR(none.X_TG.linear().col(2).y(), -1.0, 1e-9);  // z: the -y face (toward facing_B)
  EXPECT_NEAR(none.X_TG.translation().y(), -0.005, 5e-5);  // on its surface (FCL distances: ~20 um)
  EXPECT_NEAR(std::abs(none.X_TG.linear().col(1).x()), 1.0, 1e-9);  // y: the box's long (x) axis
}

}  // namespace
}  // namespace bigrasp
