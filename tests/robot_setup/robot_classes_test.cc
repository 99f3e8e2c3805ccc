// `robot init` on the robot classes of issue 25, rule by rule (docs/robot_setup.md): SRDF arm groups
// and end effectors with the feet left out, feet by name or by ground contact, palm-only hands,
// sliding jaws, drive joints past 2 pi and abduction joints, the collision sampling of the joints the
// planner moves, posed Default pairs, --lenient and upstream defects. The whole chain (check, plan,
// re-check) on every class is tests/query/real_robots_test.cc.
#include <gtest/gtest.h>

#include "shared_data.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "data/robot_zoo.h"
#include "grasp/hand_model.h"
#include "kinematics/robot_profile.h"
#include "robot_setup/profile_draft.h"
#include "robot_setup/setup_test_util.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

struct Drafted {
  RobotInitResult result;
  std::string profile_path;
  std::string error;
};

Drafted Draft(const std::string& key, const std::string& urdf, const std::string& srdf = "",
              const std::function<void(RobotInitOptions&)>& edit = {}) {
  const auto dir = testing::TempDir("classes_" + key);
  RobotInitOptions o;
  o.urdf_path = urdf;
  o.srdf_path = srdf;
  o.profile_path = (dir / (key + ".json")).string();
  o.collision.num_samples = 300;
  if (edit) edit(o);
  Drafted d;
  d.profile_path = o.profile_path;
  try {
    d.result = DraftRobotProfile(o);
  } catch (const Error& e) {
    d.error = e.what();
  }
  return d;
}

bool Said(const RobotInitResult& r, const std::string& needle) {
  for (const std::string& l : r.report)
    if (l.find(needle) != std::string::npos) return true;
  for (const std::string& l : r.warnings)
    if (l.find(needle) != std::string::npos) return true;
  return false;
}

testing::ZooFiles Zoo(testing::ZooRobot r) {
  return testing::WriteZooRobot(testing::TempDir(std::string("zoo_") + testing::ZooRobotName(r)).string(), r);
}

// Every occurrence of `from` replaced (plain text; no std::regex: GCC 12's <regex> trips
// -Wmaybe-uninitialized in the sanitizer build).
std::string ReplaceAll(std::string s, const std::string& from, const std::string& to, bool first_only = false) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
    if (first_only) break;
  }
  return s;
}

// The text without its lines that contain `needle`.
std::string DropLines(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string out, line;
  while (std::getline(in, line)) {
    if (line.find(needle) == std::string::npos) out += line + "\n";
  }
  return out;
}

std::string ReadAll(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// ---- arms ------------------------------------------------------------------------------------

TEST(RobotClasses, SrdfEndEffectorsChooseTheArmsAndTheFeetAreLeftOut) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kHumanoidSrdf);
  const Drafted d = Draft("humanoid_srdf", f.urdf, f.srdf);
  ASSERT_EQ(d.error, "");
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  EXPECT_EQ(p.center_of_arms_link(), "chest");
  EXPECT_EQ(p.arm(Side::kLeft).root_link, "l_shoulder_pitch_link");
  EXPECT_EQ(p.arm(Side::kRight).tip_link, "r_palm");
  EXPECT_TRUE(Said(d.result, "end effector 'l_foot' at 'l_leg_sole' is a foot")) << d.result.report[1];
  EXPECT_TRUE(Said(d.result, "arm from the SRDF's end effector 'l_hand'"));
  // Without the end effectors the joint-list groups name the arms (the legs' groups are feet).
  const std::string srdf = DropLines(ReadAll(f.srdf), "<end_effector");
  const std::string groups_only = (fs::path(f.srdf).parent_path() / "groups_only.srdf").string();
  std::ofstream(groups_only) << srdf;
  const Drafted g = Draft("humanoid_groups", f.urdf, groups_only);
  ASSERT_EQ(g.error, "");
  EXPECT_TRUE(Said(g.result, "arm from the SRDF's group 'l_arm'"));
  EXPECT_TRUE(Said(g.result, "group 'l_leg' at 'l_leg_foot' is a foot"));
  const RobotProfile pg = RobotProfile::Load(g.profile_path);
  EXPECT_EQ(pg.arm(Side::kLeft).root_link, "l_shoulder_pitch_link");
}

// TALOS as shipped: end effectors only for the feet, arm groups as chains with joint lists.
TEST(RobotClasses, TalosSrdfArmGroupsWinOverItsFootEndEffectors) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string t = BIGRASP_SHARED_DATA "/robots/packages/example-robot-data/robots/talos_data";
  const Drafted d = Draft("talos", t + "/robots/talos_full_v2.urdf", t + "/srdf/talos.srdf", [](RobotInitOptions& o) {
    o.package_paths = {BIGRASP_SHARED_DATA "/robots/packages"};
  });
  ASSERT_EQ(d.error, "");
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  EXPECT_EQ(p.center_of_arms_link(), "torso_2_link");
  EXPECT_EQ(p.arm(Side::kLeft).root_link, "arm_left_1_link");
  EXPECT_EQ(p.arm(Side::kRight).root_link, "arm_right_1_link");
  EXPECT_EQ(p.ArmsChain().dof(), 14);
  EXPECT_EQ(p.BaseChain().dof(), 2);  // torso_1, torso_2
  // The gripper: one actuated joint, six mimics; closed at its lower limit.
  ASSERT_EQ(p.hand(Side::kLeft).fingers.size(), 1u);
  EXPECT_EQ(p.hand(Side::kLeft).fingers[0].joints[0], "gripper_left_joint");
  EXPECT_LT(p.hand(Side::kLeft).fingers[0].closed[0], p.hand(Side::kLeft).fingers[0].open[0]);
  // The arms hang against the thighs at zero: those pairs collide there but rarely elsewhere, so
  // they stay checked (posed), and the sampling moved 16 joints (2 x 7 arms, 2 torso; the hands
  // open), not the legs and the head.
  bool arm_leg_posed = false;
  for (const DisabledLinkPair& pr : d.result.collision.posed_default) {
    const std::string a = d.result.link_names[pr.link_a], b = d.result.link_names[pr.link_b];
    arm_leg_posed = arm_leg_posed || (a.find("leg_") == 0 && b.find("arm_") == 0) || (b.find("leg_") == 0 && a.find("arm_") == 0);
  }
  EXPECT_TRUE(arm_leg_posed);
  EXPECT_EQ(d.result.collision.num_sampled_joints, 18);  // + the two gripper joints (set open again)
  for (const auto& pr : p.ignored_pairs()) {
    const std::string a = p.model().link(pr.first).name, b = p.model().link(pr.second).name;
    EXPECT_FALSE(a == "leg_left_3_link" && b == "arm_left_7_link") << "an arm-thigh pair was disabled";
  }
}

TEST(RobotClasses, LegsAreNotArmsByNameOrByTouchingTheGround) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kHumanoidRigid);
  const Drafted d = Draft("rigid", f.urdf);
  ASSERT_EQ(d.error, "");
  EXPECT_TRUE(Said(d.result, "not an arm: l_leg_hip_yaw_link -> l_leg_sole"));
  // The same robot with neutral leg names: the ground contact of the zero pose decides.
  std::string urdf = ReadAll(f.urdf);
  urdf = ReplaceAll(urdf, "_leg_", "_limb_");
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"foot", "pad"}, {"sole", "end"}, {"knee", "mid"}, {"ankle", "low"}}) {
    urdf = ReplaceAll(urdf, from, to);
  }
  const std::string neutral = (fs::path(f.urdf).parent_path() / "neutral.urdf").string();
  std::ofstream(neutral) << urdf;
  const Drafted n = Draft("rigid_neutral", neutral);
  ASSERT_EQ(n.error, "");
  EXPECT_TRUE(Said(n.result, "touches the ground plane of the zero pose"));
  const RobotProfile p = RobotProfile::Load(n.profile_path);
  EXPECT_EQ(p.arm(Side::kLeft).root_link, "l_shoulder_pitch_link");
}

// ---- hands -----------------------------------------------------------------------------------

TEST(RobotClasses, RigidHandsArePalmOnlyWithTheGraspFrameOnTheInnerFace) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kHumanoidRigid);
  const Drafted d = Draft("rigid_palm", f.urdf);
  ASSERT_EQ(d.error, "");
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  const std::vector<Pose> X_BK = p.model().ForwardKinematics(p.OpenHandsQ());
  for (Side s : {Side::kLeft, Side::kRight}) {
    EXPECT_TRUE(p.hand(s).palm_only());
    const Pose X_BG = p.X_BG(s, X_BK);
    // z points at the other hand (the body's midline: -y for the left hand), from the palm face
    // 3.5 cm off the palm link's axis (the mitten sits 1.5 cm toward it, 2 cm half-thick).
    const double toward_midline = s == Side::kLeft ? -1.0 : 1.0;
    EXPECT_GT(toward_midline * X_BG.linear().col(2).y(), 0.99) << SideName(s);
    const Pose X_TG = X_BK[p.model().LinkIndex(p.arm(s).tip_link)].inverse() * X_BG;
    EXPECT_NEAR(std::abs(X_TG.translation().y()), 0.035, 1e-4) << SideName(s);
    // y along the hand's length (the palm link's z).
    EXPECT_NEAR(std::abs(X_TG.linear().col(1).z()), 1.0, 1e-6) << SideName(s);
    EXPECT_NEAR(p.hand(s).max_grasp_radius, 0.25 * 0.09, 1e-4) << SideName(s);
    const HandModel hand = HandModel::Build(p, s);
    EXPECT_EQ(hand.num_fingers(), 0);
  }
}

TEST(RobotClasses, SlidingJawsOpenAtTheirWidestAndGraspBetweenThePads) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kSlidingJaw);
  const Drafted d = Draft("jaws", f.urdf);
  ASSERT_EQ(d.error, "");
  EXPECT_TRUE(Said(d.result, "from the opposite jaw"));
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  const HandSpec& h = p.hand(Side::kLeft);
  ASSERT_EQ(h.fingers.size(), 1u);
  EXPECT_EQ(h.fingers[0].open[0], 0.045);
  EXPECT_EQ(h.fingers[0].closed[0], 0.008);
  // Between the pads (on the palm's axis), at their mid-depth, approaching along the palm's z.
  EXPECT_NEAR(h.X_KG.translation().x(), 0.0, 1e-6);
  EXPECT_NEAR(h.X_KG.translation().y(), 0.0, 1e-6);
  EXPECT_NEAR(h.X_KG.translation().z(), 0.035, 1e-6);
  EXPECT_NEAR(h.X_KG.linear().col(2).z(), 1.0, 1e-9);
  // The open jaws are 90 mm apart: the largest ball is their half gap, less the 10 % margin.
  EXPECT_NEAR(h.max_grasp_radius, 0.9 * 0.045, 2e-4);
}

TEST(RobotClasses, UnderactuatedHandHoldsItsSpreadJointAndClosesItsDriveJoints) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kUnderactuated);
  const Drafted d = Draft("underactuated", f.urdf);
  ASSERT_EQ(d.error, "") << "the uncertain guesses of before are decided";
  EXPECT_TRUE(Said(d.result, "is an abduction (spread) joint"));
  EXPECT_TRUE(Said(d.result, "it moves no geometry itself (a drive joint)"));
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  const HandSpec& h = p.hand(Side::kLeft);
  ASSERT_EQ(h.held.size(), 1u);
  EXPECT_EQ(h.held[0].first, "left_f1_spread_joint");
  EXPECT_EQ(h.held[0].second, 0.0);
  ASSERT_EQ(h.fingers.size(), 3u);
  for (const FingerSpec& fs : h.fingers) {
    // +-6.5 rad limits: only [0, 6.5] moves the phalanges (0.25 x 6.4 and 0.2 x 6.5 reach their
    // limits); open at 0, closed at 6.5.
    EXPECT_EQ(fs.open[0], 0.0) << fs.name;
    EXPECT_EQ(fs.closed[0], 6.5) << fs.name;
  }
  // The hand model keeps the held joint (and its mimic twin) still: closing moves no spread link.
  const HandModel hand = HandModel::Build(p, Side::kLeft);
  for (const HandJoint& j : hand.hand_joints()) EXPECT_EQ(j.name.find("spread"), std::string::npos) << j.name;
  EXPECT_EQ(hand.num_fingers(), 3);
  // A robot configuration from the profile holds the spread joint at its value.
  VecX q = p.model().ZeroQ();
  q[p.model().QIndex("left_f1_spread_joint")] = 1.0;
  p.SetHandClosure(Side::kLeft, 0.7, &q);
  EXPECT_EQ(q[p.model().QIndex("left_f1_spread_joint")], 0.0);
}

TEST(RobotClasses, HeldJointsAreCheckedWhenTheProfileLoads) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kUnderactuated);
  const Drafted d = Draft("held_bad", f.urdf);
  ASSERT_EQ(d.error, "");
  const std::string text = ReadAll(d.profile_path);
  auto load_with = [&](const std::string& from, const std::string& to) {
    const std::string bad = ReplaceAll(text, from, to, /*first_only=*/true);
    const std::string path = d.profile_path + ".bad.json";
    std::ofstream(path) << bad;
    return testing::ErrorOf([&] { RobotProfile::Load(path); });
  };
  EXPECT_NE(load_with("\"left_f1_spread_joint\": 0.0", "\"left_f2_spread_joint\": 0.0").find("not actuated"),
            std::string::npos);
  EXPECT_NE(load_with("\"left_f1_spread_joint\": 0.0", "\"nope\": 0.0").find("held_joints names joint 'nope'"),
            std::string::npos);
  EXPECT_NE(load_with("\"left_f1_spread_joint\": 0.0", "\"left_f1_drive_joint\": 0.0").find("also a finger joint"),
            std::string::npos);
}

// ---- upstream defects ------------------------------------------------------------------------

TEST(RobotClasses, LenientSkipsAMimicOfAMissingJointAndRecordsIt) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kGeometrylessLinks);
  const std::string urdf = ReplaceAll(ReadAll(f.urdf), "<mimic joint=\"left_finger_a_joint\"",
                                              "<mimic joint=\"left_finger_ghost_joint\"");
  const std::string path = (fs::path(f.urdf).parent_path() / "defect.urdf").string();
  std::ofstream(path) << urdf;
  const Drafted strict = Draft("defect", path);
  EXPECT_NE(strict.error.find("mimic joint 'left_finger_b_joint' follows joint 'left_finger_ghost_joint' which does "
                              "not exist"),
            std::string::npos)
      << strict.error;
  EXPECT_NE(strict.error.find("defect.urdf"), std::string::npos) << strict.error;
  const Drafted lenient = Draft("defect_lenient", path, "", [](RobotInitOptions& o) { o.lenient = true; });
  ASSERT_EQ(lenient.error, "");
  EXPECT_TRUE(Said(lenient.result, "--lenient: urdf"));
  const RobotProfile p = RobotProfile::Load(lenient.profile_path);
  EXPECT_TRUE(p.lenient());
  ASSERT_EQ(p.skipped().size(), 1u);
  EXPECT_NE(p.skipped()[0].find("left_finger_ghost_joint"), std::string::npos);
  EXPECT_NE(ReadAll(lenient.profile_path).find("\"lenient_skipped\""), std::string::npos);
  // The twin moves on its own now: the left hand has two fingers.
  EXPECT_EQ(p.hand(Side::kLeft).fingers.size(), 2u);
}

TEST(RobotClasses, LenientSkipsSrdfElementsNamingMissingLinks) {
  const testing::ZooFiles f = Zoo(testing::ZooRobot::kHumanoidSrdf);
  std::string srdf = ReadAll(f.srdf);
  srdf = ReplaceAll(srdf, "</robot>",
                            "  <end_effector name=\"ghost_hand\" parent_link=\"ghost_palm\" group=\"l_gripper\"/>\n"
                            "  <disable_collisions link1=\"ghost_palm\" link2=\"chest\" reason=\"Never\"/>\n</robot>");
  const std::string path = (fs::path(f.srdf).parent_path() / "defect.srdf").string();
  std::ofstream(path) << srdf;
  const Drafted strict = Draft("srdf_defect", f.urdf, path);
  EXPECT_NE(strict.error.find("end effector 'ghost_hand' names link 'ghost_palm' which is not in the URDF"),
            std::string::npos)
      << strict.error;
  EXPECT_NE(strict.error.find("defect.srdf"), std::string::npos) << strict.error;
  const Drafted lenient = Draft("srdf_defect_lenient", f.urdf, path, [](RobotInitOptions& o) { o.lenient = true; });
  ASSERT_EQ(lenient.error, "");
  const RobotProfile p = RobotProfile::Load(lenient.profile_path);
  EXPECT_EQ(p.arm(Side::kLeft).tip_link, "l_palm");
  // The bad end effector (robot init) and the bad pair (robot init and the profile load).
  int skipped = 0;
  for (const std::string& w : lenient.result.warnings) skipped += w.find("ghost_palm") != std::string::npos;
  EXPECT_EQ(skipped, 2);
  ASSERT_EQ(p.skipped().size(), 1u);
  EXPECT_NE(p.skipped()[0].find("disable_collisions"), std::string::npos);
}

// A relative --package-path is taken from the current directory, not the URDF's.
TEST(RobotClasses, RelativePackagePathIsTakenFromTheCurrentDirectory) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string t = BIGRASP_SHARED_DATA "/robots/packages/example-robot-data/robots/talos_data";
  const fs::path here = fs::current_path();
  fs::current_path(BIGRASP_SHARED_DATA "/robots");
  const Drafted d = Draft("talos_relative", t + "/robots/talos_full_v2.urdf", "", [](RobotInitOptions& o) {
    o.package_paths = {"packages"};
    o.collision.num_samples = 0;
  });
  fs::current_path(here);
  EXPECT_EQ(d.error, "");
  // A directory that does not exist is one error line naming it.
  const Drafted bad = Draft("talos_bad_pp", t + "/robots/talos_full_v2.urdf", "", [](RobotInitOptions& o) {
    o.package_paths = {"no_such_packages"};
  });
  EXPECT_NE(bad.error.find("no_such_packages' is not a directory"), std::string::npos) << bad.error;
}

}  // namespace
}  // namespace bigrasp
