#include "robot_setup/arm_finder.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include "robot_setup/setup_test_util.h"

namespace bigrasp {
namespace {

using testing::ToyArm;
using testing::ToyUrdf;

RobotModel LoadToy(const std::string& name, const std::vector<ToyArm>& arms, const std::string& extra = "") {
  const auto path = testing::TempDir("arm_finder_" + name) / "toy.urdf";
  testing::WriteText(path, ToyUrdf(arms, extra));
  return RobotModel::LoadUrdf(path.string());
}

std::string Name(const RobotModel& m, int link) { return link >= 0 ? m.link(link).name : "(none)"; }

TEST(ArmFinderTest, NameSideCueSplitsTokens) {
  EXPECT_EQ(NameSideCue("l_shoulder_pan_link"), 1);
  EXPECT_EQ(NameSideCue("Shoulder_1_L"), 1);
  EXPECT_EQ(NameSideCue("yumi_link_1_l"), 1);
  EXPECT_EQ(NameSideCue("EndArmL"), 1);  // lower-to-upper case change splits "Arm" | "L"
  EXPECT_EQ(NameSideCue("LeftArm"), 1);
  EXPECT_EQ(NameSideCue("r_wrist_roll_link"), -1);
  EXPECT_EQ(NameSideCue("Right_Arm_Base"), -1);
  EXPECT_EQ(NameSideCue("r_gripper_l_finger_joint"), 0);  // both
  EXPECT_EQ(NameSideCue("roll_link"), 0);                 // "roll" is not "r"
  EXPECT_EQ(NameSideCue("torso_lift_link"), 0);
}

TEST(ArmFinderTest, Pr2ArmsLeaveTheTorsoAndEndAtTheGripperPalms) {
  BIGRASP_NEEDS_SHARED_DATA();
  const RobotModel m = RobotModel::LoadUrdf(testing::Pr2Urdf());
  const ArmSearch s = FindArmCandidates(m);
  ASSERT_EQ(s.arms.size(), 2u);
  for (const ArmCandidate& c : s.arms) {
    EXPECT_EQ(Name(m, c.branch_link), "torso_lift_link");
    EXPECT_EQ(c.joints.size(), 7u);
    const std::string side = Name(m, c.root_link).substr(0, 2);  // "l_" or "r_"
    EXPECT_EQ(Name(m, c.root_link), side + "shoulder_pan_link");
    EXPECT_EQ(Name(m, c.last_joint_link), side + "wrist_roll_link");
    EXPECT_EQ(Name(m, c.hand_link), side + "gripper_palm_link");
    // The wrist roll link has one child (the palm), the palm several: the hand mounts there.
    EXPECT_EQ(Name(m, c.tip_link), side + "gripper_palm_link");
  }
  // The head (2 DoF) and the tilting laser (1 DoF) leave the torso too and are rejected.
  std::string rejected;
  for (const auto& r : s.rejected) rejected += r + "\n";
  EXPECT_NE(rejected.find("head"), std::string::npos) << rejected;
  EXPECT_NE(rejected.find("laser_tilt"), std::string::npos) << rejected;
}

TEST(ArmFinderTest, Armar3TipIsWhereTheHandPartsBranch) {
  const RobotModel m = RobotModel::LoadUrdf(testing::Armar3Urdf());
  const ArmSearch s = FindArmCandidates(m);
  ASSERT_EQ(s.arms.size(), 2u);
  std::set<std::string> roots, tips, hands;
  for (const ArmCandidate& c : s.arms) {
    EXPECT_EQ(Name(m, c.branch_link), "Center_of_Arms");
    EXPECT_EQ(c.joints.size(), 7u);
    roots.insert(Name(m, c.root_link));
    tips.insert(Name(m, c.tip_link));
    hands.insert(Name(m, c.hand_link));
  }
  EXPECT_EQ(roots, (std::set<std::string>{"Left_Arm_Base", "Right_Arm_Base"}));
  // Wrist_2_X -> EndArmX -> Hand_X_Base (TCP/GCP frames and the palm hang here) -> Hand_Palm_1_X
  // (where the thumb and the other fingers' moving joints branch).
  EXPECT_EQ(tips, (std::set<std::string>{"Hand_L_Base", "Hand_R_Base"}));
  EXPECT_EQ(hands, (std::set<std::string>{"Hand_Palm_1_L", "Hand_Palm_1_R"}));
  // The platform / hip chain from the root is not an arm (it carries both arms).
  for (const auto& r : s.rejected) EXPECT_EQ(r.find("Yaw_Platform' -> 'Hand"), std::string::npos) << r;
}

TEST(ArmFinderTest, SidesFromNamesAndGeometry) {
  BIGRASP_NEEDS_SHARED_DATA();
  {
    const RobotModel m = RobotModel::LoadUrdf(testing::Pr2Urdf());
    const ArmSearch s = FindArmCandidates(m);
    ASSERT_EQ(s.arms.size(), 2u);
    const SideDecision d = DecideSides(m, s.arms[0], s.arms[1]);
    EXPECT_TRUE(d.certain);
    EXPECT_EQ(d.decision, "names and geometry agree");
    EXPECT_EQ(Name(m, s.arms[d.left].root_link), "l_shoulder_pan_link");
  }
  {
    // ARMAR-III's base frame has +x to the robot's right, +y forward: the y rule cannot decide.
    const RobotModel m = RobotModel::LoadUrdf(testing::Armar3Urdf());
    const ArmSearch s = FindArmCandidates(m);
    ASSERT_EQ(s.arms.size(), 2u);
    const SideDecision d = DecideSides(m, s.arms[0], s.arms[1]);
    EXPECT_TRUE(d.certain);
    EXPECT_EQ(d.decision, "decided by the names (geometry inconclusive)");
    EXPECT_EQ(Name(m, s.arms[d.left].root_link), "Left_Arm_Base");
  }
  {
    // No side tokens: geometry alone (the arm at y > 0 is left).
    const RobotModel m = LoadToy("geom", {{"a_", 0, -0.2}, {"b_", 0, 0.2}});
    const ArmSearch s = FindArmCandidates(m);
    ASSERT_EQ(s.arms.size(), 2u);
    const SideDecision d = DecideSides(m, s.arms[0], s.arms[1]);
    EXPECT_TRUE(d.certain);
    EXPECT_EQ(Name(m, s.arms[d.left].root_link), "b_link1");
  }
  {
    // Names say left where the geometry says right: flagged, names used.
    const RobotModel m = LoadToy("disagree", {{"l_", 0, -0.2}, {"r_", 0, 0.2}});
    const ArmSearch s = FindArmCandidates(m);
    ASSERT_EQ(s.arms.size(), 2u);
    const SideDecision d = DecideSides(m, s.arms[0], s.arms[1]);
    EXPECT_FALSE(d.certain);
    EXPECT_EQ(Name(m, s.arms[d.left].root_link), "l_link1");
  }
  {
    // Neither: arms one above the other, no tokens.
    const RobotModel m = LoadToy("neither", {{"a_", 0, 0, 0.6}, {"b_", 0, 0, 1.2}});
    const ArmSearch s = FindArmCandidates(m);
    ASSERT_EQ(s.arms.size(), 2u);
    EXPECT_FALSE(DecideSides(m, s.arms[0], s.arms[1]).certain);
  }
}

TEST(ArmFinderTest, CountsCandidatesAndExplainsRejections) {
  EXPECT_EQ(FindArmCandidates(LoadToy("three", {{"a_", 0, -0.3}, {"b_", 0, 0}, {"c_", 0, 0.3}})).arms.size(), 3u);
  const ArmSearch one = FindArmCandidates(LoadToy("one", {{"a_", 0, 0}}));
  EXPECT_EQ(one.arms.size(), 0u);
  ASSERT_EQ(one.rejected.size(), 1u);
  EXPECT_NE(one.rejected[0].find("no other arm leaves a common link"), std::string::npos) << one.rejected[0];
  // 5 DoF arms are outside 6-7.
  const ArmSearch short_arms = FindArmCandidates(LoadToy("short", {{"l_", 0, 0.2, 1, 5}, {"r_", 0, -0.2, 1, 5}}));
  EXPECT_EQ(short_arms.arms.size(), 0u);
  ASSERT_GE(short_arms.rejected.size(), 2u);
  EXPECT_EQ(short_arms.rejected[0], "'torso' -> 'l_palm': 5 DoF (an arm needs 6-7)");
  // A gripper without moving joints: the chain ends where no moving joint follows, a palm-only
  // hand (issue 25: rigid hands are arms too); its tip is the palm, where the fixed jaws branch.
  const ArmSearch fixed = FindArmCandidates(LoadToy("fixedjaws", {{"l_", 0, 0.2, 1, 7, "none"},
                                                                  {"r_", 0, -0.2, 1, 7}}));
  ASSERT_EQ(fixed.arms.size(), 2u);
  EXPECT_TRUE(fixed.rejected.empty());
  int palm_only = 0;
  for (const ArmCandidate& c : fixed.arms) {
    if (!c.palm_only) continue;
    ++palm_only;
    EXPECT_EQ(c.joints.size(), 7u);
  }
  EXPECT_EQ(palm_only, 1);
}

}  // namespace
}  // namespace bigrasp
