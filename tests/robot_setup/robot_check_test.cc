// `robot check` (robot_setup/robot_check.h): working profiles pass; each kind of broken profile gets its
// plain-word warning and fails.
#include "robot_setup/robot_check.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <fstream>
#include <sstream>

#include "data/test_robots.h"

namespace bigrasp {
namespace {

std::string Dir() { return ::testing::TempDir() + "/robot_check_test"; }

// Writes a copy of a generated profile with `from` replaced by `to` (once), returns its path.
std::string Edited(const std::string& profile, const std::string& from, const std::string& to,
                   const std::string& suffix) {
  std::ifstream in(profile);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  // Both hands get the change.
  const size_t at2 = text.find(from);
  if (at2 != std::string::npos) text.replace(at2, from.size(), to);
  const std::string out = profile.substr(0, profile.size() - 5) + "_" + suffix + ".json";
  testing::detail::WriteFileAtomically(out, text);
  return out;
}

bool HasWarning(const RobotCheckReport& r, const std::string& words) {
  for (const std::string& w : r.warnings)
    if (w.find(words) != std::string::npos) return true;
  return false;
}

std::string Warnings(const RobotCheckReport& r) {
  std::string s;
  for (const std::string& w : r.warnings) s += "  " + w + "\n";
  return s;
}

RobotCheckOptions Fast() {
  RobotCheckOptions o;
  o.self_collision_samples = 200;
  return o;
}

TEST(RobotCheck, GeneratedCoupledHandsPass) {
  for (testing::TestHand kind : {testing::TestHand::kUnderactuated3, testing::TestHand::kParallelJaw}) {
    const RobotProfile p = RobotProfile::Load(testing::WriteTestRobot(Dir(), kind));
    const RobotCheckReport r = CheckRobot(p, Fast());
    SCOPED_TRACE(p.name());
    EXPECT_TRUE(r.ok) << Warnings(r);
    for (const HandCheck& h : r.hands) {
      EXPECT_GE(h.best_contacts, kind == testing::TestHand::kUnderactuated3 ? 3 : 2);
      EXPECT_EQ(h.best_fingers, kind == testing::TestHand::kUnderactuated3 ? 3 : 2);
    }
    EXPECT_TRUE(r.bar_force_closure);
    EXPECT_TRUE(r.default_pose_pairs.empty());
  }
}

TEST(RobotCheck, RigidCouplingStopsAfterTheFirstContact) {
  const RobotProfile p =
      RobotProfile::Load(testing::WriteTestRobot(Dir(), testing::TestHand::kUnderactuated3, /*rigid=*/true));
  const RobotCheckReport r = CheckRobot(p, Fast());
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(HasWarning(r, "the left hand stops after its first contact")) << Warnings(r);
  EXPECT_TRUE(HasWarning(r, "\"coupling\": \"rigid\"")) << Warnings(r);
}

TEST(RobotCheck, GraspFrameBeyondTheFingertips) {
  const std::string base = testing::WriteTestRobot(Dir(), testing::TestHand::kUnderactuated3);
  // 5.5 cm above the palm is where the fingers close; 15.5 cm is 4 cm beyond their tips.
  const RobotProfile p = RobotProfile::Load(Edited(base, "\"xyz\": [0, 0, 0.055]", "\"xyz\": [0, 0, 0.155]", "far"));
  const RobotCheckReport r = CheckRobot(p, Fast());
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(HasWarning(r, "no finger of the left hand reaches a cylinder")) << Warnings(r);
  EXPECT_TRUE(HasWarning(r, "beyond the fingertips")) << Warnings(r);
}

TEST(RobotCheck, OpenAndClosedSwapped) {
  const std::string base = testing::WriteTestRobot(Dir(), testing::TestHand::kParallelJaw);
  const RobotProfile p =
      RobotProfile::Load(Edited(base, "\"open\": [0.0], \"closed\": [0.04]", "\"open\": [0.04], \"closed\": [0.0]", "swapped"));
  const RobotCheckReport r = CheckRobot(p, Fast());
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(HasWarning(r, "open and closed look swapped for finger group 'jaws' of the left hand")) << Warnings(r);
}

TEST(RobotCheck, SelfCollisionOfTheDefaultPoseIsReported) {
  BIGRASP_NEEDS_SHARED_DATA();
  // The hand-written PR2 test profile ignores adjacent links only: its collision meshes overlap.
  const RobotProfile p = RobotProfile::Load(BIGRASP_SOURCE_DIR "/tests/data/robots/pr2.json");
  const RobotCheckReport r = CheckRobot(p, Fast());
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.default_pose_pairs.empty());
  EXPECT_TRUE(HasWarning(r, "the default pose (zero joints, open hands) is in self-collision")) << Warnings(r);
  EXPECT_TRUE(HasWarning(r, "l_shoulder_pan_link / l_upper_arm_link")) << Warnings(r);
  // Its grippers themselves are fine.
  for (const HandCheck& h : r.hands) EXPECT_EQ(h.best_fingers, 2);
  EXPECT_TRUE(r.bar_force_closure);
}

TEST(RobotCheck, BundledArmar3Passes) {
  const RobotProfile p = RobotProfile::Load(BIGRASP_SOURCE_DIR "/data/robots/armar3/armar3.json");
  const RobotCheckReport r = CheckRobot(p, Fast());
  EXPECT_TRUE(r.ok) << Warnings(r);
  for (const HandCheck& h : r.hands) EXPECT_EQ(h.best_fingers, 5);
}

}  // namespace
}  // namespace bigrasp
