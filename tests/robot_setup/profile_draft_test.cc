#include "robot_setup/profile_draft.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <cmath>
#include <set>

#include "core/pose.h"
#include "kinematics/robot_profile.h"
#include "robot_setup/setup_test_util.h"
#include "robot_setup/srdf.h"

namespace bigrasp {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::set<std::vector<std::string>> FingerJoints(const HandSpec& h) {
  std::set<std::vector<std::string>> out;
  for (const FingerSpec& f : h.fingers) out.insert(f.joints);
  return out;
}

// The draft against a hand-written profile of the same URDF: arms, finger joint groups, hand
// links. Grasp frames are compared by the callers (the hand-written ones differ in kind).
void ExpectSameStructure(const RobotProfile& draft, const RobotProfile& ref, bool tips_too = true) {
  EXPECT_EQ(draft.base_link(), ref.base_link());
  EXPECT_EQ(draft.center_of_arms_link(), ref.center_of_arms_link());
  for (Side s : {Side::kLeft, Side::kRight}) {
    EXPECT_EQ(draft.arm(s).root_link, ref.arm(s).root_link) << SideName(s);
    if (tips_too) {
      EXPECT_EQ(draft.arm(s).tip_link, ref.arm(s).tip_link) << SideName(s);
    }
    EXPECT_EQ(FingerJoints(draft.hand(s)), FingerJoints(ref.hand(s))) << SideName(s);
  }
}

void ExpectGraspFramesNear(const RobotProfile& draft, const RobotProfile& ref, double metres, double rad) {
  for (Side s : {Side::kLeft, Side::kRight}) {
    const Pose a = draft.X_BG(s, draft.model().ZeroQ()), b = ref.X_BG(s, ref.model().ZeroQ());
    EXPECT_LT(TranslationDistance(a, b), metres) << SideName(s);
    EXPECT_LT(RotationAngle(a, b), rad) << SideName(s);
  }
}

TEST(ProfileDraftTest, Pr2DraftLoadsAndMatchesTheTestProfile) {
  BIGRASP_NEEDS_SHARED_DATA();
  const testing::Draft& d = testing::DraftOf("pr2", testing::Pr2Urdf());
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  EXPECT_TRUE(p.Check().empty());
  EXPECT_EQ(p.ArmsChain().dof(), 14);
  const RobotProfile ref = RobotProfile::Load(testing::Pr2TestProfile());
  // The test profile ends the arms at the wrist roll link; the draft at the gripper palm that the
  // hand hangs from (the wrist roll link has no geometry and one child, the palm, fixed to it).
  ExpectSameStructure(p, ref, /*tips_too=*/false);
  for (Side s : {Side::kLeft, Side::kRight}) {
    const std::string x = s == Side::kLeft ? "l_" : "r_";
    EXPECT_EQ(p.arm(s).tip_link, x + "gripper_palm_link");
    const std::vector<std::string>& links = p.hand(s).links;
    EXPECT_EQ(std::set<std::string>(links.begin(), links.end()),
              std::set<std::string>(ref.hand(s).links.begin(), ref.hand(s).links.end()));
    EXPECT_GT(p.hand(s).max_grasp_radius, 0.03);  // the jaws open to about 9 cm
    EXPECT_LT(p.hand(s).max_grasp_radius, 0.05);
  }
  // The hand-written tool frames sit 0.18 m ahead of the palm; the draft's grasp point is where
  // the half-closed fingertips meet: same axis, a little nearer the palm.
  for (Side s : {Side::kLeft, Side::kRight}) {
    const Pose a = p.X_BG(s, p.model().ZeroQ()), b = ref.X_BG(s, ref.model().ZeroQ());
    EXPECT_LT((a.translation() - b.translation()).norm(), 0.03);
    EXPECT_LT(std::acos(std::min(1.0, a.linear().col(2).dot(b.linear().col(2)))), 5 * kDeg);
  }
}

TEST(ProfileDraftTest, YumiDraftLoadsAndMatchesTheTestProfile) {
  BIGRASP_NEEDS_SHARED_DATA();
  const testing::Draft& d = testing::DraftOf("yumi", testing::YumiUrdf());
  const RobotProfile p = RobotProfile::Load(d.profile_path);
  EXPECT_TRUE(p.Check().empty());
  EXPECT_EQ(p.ArmsChain().dof(), 14);
  const RobotProfile ref = RobotProfile::Load(testing::YumiTestProfile());
  ExpectSameStructure(p, ref);
  for (Side s : {Side::kLeft, Side::kRight}) {
    EXPECT_EQ(std::set<std::string>(p.hand(s).links.begin(), p.hand(s).links.end()),
              std::set<std::string>(ref.hand(s).links.begin(), ref.hand(s).links.end()));
  }
  // The test profile puts G 0.12 m along the gripper base's z; the draft between the finger pads.
  ExpectGraspFramesNear(p, ref, 0.02, 5 * kDeg);
}

TEST(ProfileDraftTest, Armar3DraftMatchesTheHandWrittenProfile) {
  const RobotProfile ref = RobotProfile::Load(testing::Armar3Profile());
  for (const bool with_srdf : {false, true}) {
    const testing::Draft& d = with_srdf ? testing::DraftOf("armar3_srdf", testing::Armar3Urdf(), testing::Armar3Srdf())
                                        : testing::DraftOf("armar3", testing::Armar3Urdf());
    const RobotProfile p = RobotProfile::Load(d.profile_path);
    EXPECT_TRUE(p.Check().empty());
    ExpectSameStructure(p, ref);
    for (Side s : {Side::kLeft, Side::kRight}) {
      EXPECT_EQ(std::set<std::string>(p.hand(s).links.begin(), p.hand(s).links.end()),
                std::set<std::string>(ref.hand(s).links.begin(), ref.hand(s).links.end()));
    }
    ExpectGraspFramesNear(p, ref, 0.01, 10 * kDeg);
    // Every pair the hand-written profile ignores is ignored by the draft.
    for (const auto& pr : ref.ignored_pairs()) {
      const RobotModel& m = ref.model();
      if (m.link(pr.first).collision.empty() || m.link(pr.second).collision.empty()) continue;
      EXPECT_TRUE(p.IsIgnoredPair(pr.first, pr.second)) << m.link(pr.first).name << " - " << m.link(pr.second).name;
    }
    if (with_srdf) {
      // The bundled SRDF has no groups: the arms come from the URDF tree, and the report says so.
      bool said = false;
      for (const std::string& line : d.result.report) said = said || line.find("names no two arms") != std::string::npos;
      EXPECT_TRUE(said);
      EXPECT_EQ(p.srdf_path(), ref.srdf_path());  // the input SRDF is referenced, its pairs kept
      EXPECT_EQ(d.result.collision.Count(DisableReason::kKept), 12);
    }
  }
}

TEST(ProfileDraftTest, SrdfOutHoldsThePairsInsteadOfTheProfile) {
  const testing::Draft& a = testing::DraftOf("armar3", testing::Armar3Urdf());
  const testing::Draft& b = testing::DraftOf("armar3_srdfout", testing::Armar3Urdf(), "", "armar3_out.srdf");
  const RobotProfile pa = RobotProfile::Load(a.profile_path);
  const RobotProfile pb = RobotProfile::Load(b.profile_path);
  EXPECT_NE(pb.srdf_path().find("armar3_out.srdf"), std::string::npos);
  EXPECT_EQ(pa.ignored_pairs(), pb.ignored_pairs());
  const Srdf s = ReadSrdf(pb.srdf_path());
  std::set<std::string> reasons;
  for (const SrdfDisabledPair& p : s.disabled_pairs) reasons.insert(p.reason);
  EXPECT_TRUE(reasons.count("Adjacent"));
  EXPECT_TRUE(reasons.count("Default"));
  EXPECT_EQ(s.disabled_pairs.size(), b.result.collision.pairs.size());
}

TEST(ProfileDraftTest, ArmsFromSrdfEndEffectors) {
  // Three arms in the URDF; the SRDF's end effectors name two of them.
  const auto dir = testing::TempDir("draft_srdf_arms");
  testing::WriteText(dir / "toy.urdf", testing::ToyUrdf({{"l_", 0, 0.3}, {"m_", 0, 0}, {"r_", 0, -0.3}}));
  testing::WriteText(dir / "toy.srdf", R"(<robot name="toy">
  <group name="left_arm"><chain base_link="torso" tip_link="l_palm"/></group>
  <group name="right_arm"><chain base_link="torso" tip_link="r_palm"/></group>
  <end_effector name="l_eef" parent_link="l_palm" group="l_hand" parent_group="left_arm"/>
  <end_effector name="r_eef" parent_link="r_palm" group="r_hand" parent_group="right_arm"/>
</robot>)");
  RobotInitOptions o;
  o.urdf_path = (dir / "toy.urdf").string();
  o.profile_path = (dir / "toy.json").string();
  o.collision.num_samples = 100;
  EXPECT_NE(testing::ErrorOf([&] { DraftRobotProfile(o); }).find("found 3 arm candidates"), std::string::npos);
  o.srdf_path = (dir / "toy.srdf").string();
  DraftRobotProfile(o);
  const RobotProfile p = RobotProfile::Load(o.profile_path);
  EXPECT_EQ(p.center_of_arms_link(), "torso");
  EXPECT_EQ(p.arm(Side::kLeft).root_link, "l_link1");
  EXPECT_EQ(p.arm(Side::kLeft).tip_link, "l_palm");
  EXPECT_EQ(p.arm(Side::kRight).tip_link, "r_palm");
  EXPECT_TRUE(p.Check().empty());
}

TEST(ProfileDraftTest, AmbiguitiesNameTheChoices) {
  const auto dir = testing::TempDir("draft_ambiguous");
  auto draft = [&](const std::string& name, const std::vector<testing::ToyArm>& arms,
                   std::function<void(RobotInitOptions&)> edit = nullptr, const std::string& extra = "") {
    testing::WriteText(dir / (name + ".urdf"), testing::ToyUrdf(arms, extra));
    RobotInitOptions o;
    o.urdf_path = (dir / (name + ".urdf")).string();
    o.profile_path = (dir / (name + ".json")).string();
    o.collision.num_samples = 50;
    if (edit) edit(o);
    return testing::ErrorOf([&] { DraftRobotProfile(o); });
  };
  // Three arms: the message lists them and names --arms; --arms picks two.
  const std::vector<testing::ToyArm> three{{"a_", 0, 0.3}, {"b_", 0, 0}, {"c_", 0, -0.3}};
  const std::string e3 = draft("three", three);
  EXPECT_NE(e3.find("found 3 arm candidates"), std::string::npos) << e3;
  EXPECT_NE(e3.find("a_link1 -> a_palm"), std::string::npos) << e3;
  EXPECT_NE(e3.find("--arms"), std::string::npos) << e3;
  EXPECT_EQ(draft("three", three, [](RobotInitOptions& o) { o.arm_links = {"a_palm", "c_link3"}; }), "");
  const RobotProfile picked = RobotProfile::Load((dir / "three.json").string());
  EXPECT_EQ(picked.arm(Side::kLeft).root_link, "a_link1");  // y = +0.3
  EXPECT_EQ(picked.arm(Side::kRight).root_link, "c_link1");
  EXPECT_NE(draft("three", three, [](RobotInitOptions& o) { o.arm_links = {"a_palm", "torso"}; })
                .find("--arms link 'torso' is on none of the arm candidates"),
            std::string::npos);
  // One arm.
  const std::string e1 = draft("one", {{"a_", 0, 0}});
  EXPECT_NE(e1.find("found 0 arm candidates"), std::string::npos) << e1;
  EXPECT_NE(e1.find("no other arm leaves a common link"), std::string::npos) << e1;
  // A hand without movable joint is a palm-only hand (its fingers empty), beside a gripper.
  EXPECT_EQ(draft("fixed", {{"l_", 0, 0.2, 1, 7, "none"}, {"r_", 0, -0.2}}), "");
  const RobotProfile mixed = RobotProfile::Load((dir / "fixed.json").string());
  EXPECT_TRUE(mixed.hand(Side::kLeft).palm_only());
  EXPECT_FALSE(mixed.hand(Side::kRight).palm_only());
  // Unclassifiable finger: refused, or written marked CHECK with --accept-guesses.
  const std::vector<testing::ToyArm> roll{{"l_", 0, 0.2, 1, 7, "continuous"}, {"r_", 0, -0.2}};
  const std::string eu = draft("roll", roll);
  EXPECT_NE(eu.find("cannot tell open from closed"), std::string::npos) << eu;
  EXPECT_NE(eu.find("--accept-guesses"), std::string::npos) << eu;
  EXPECT_EQ(draft("roll", roll, [](RobotInitOptions& o) { o.accept_guesses = true; }), "");
  const RobotProfile marked = RobotProfile::Load((dir / "roll.json").string());
  EXPECT_NE(marked.hand(Side::kLeft).fingers[0].name.find("CHECK"), std::string::npos);
  // Sides: no tokens, arms one above the other.
  const std::string es = draft("stacked", {{"a_", 0, 0, 0.6}, {"b_", 0, 0, 1.2}});
  EXPECT_NE(es.find("left/right: neither names nor geometry decide"), std::string::npos) << es;
  // Arms leaving different links: a head on a pan joint carries one arm and a camera tilt.
  const std::string head =
      "<link name=\"head\"/><joint name=\"head_pan\" type=\"revolute\"><parent link=\"torso\"/><child link=\"head\"/>"
      "<origin xyz=\"0 0 1.5\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
      "<link name=\"cam\"/><joint name=\"cam_tilt\" type=\"revolute\"><parent link=\"head\"/><child link=\"cam\"/>"
      "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
  testing::ToyArm on_head{"r_", 0, -0.2, 0.0};
  on_head.parent = "head";
  const std::string ed = draft("head", {{"l_", 0, 0.2}, on_head}, nullptr, head);
  EXPECT_NE(ed.find("the two arms leave different links ('torso', 'head'); Center of Arms = their common ancestor "
                    "'torso'"),
            std::string::npos)
      << ed;
}

TEST(ProfileDraftTest, BadInputIsOneLine) {
  BIGRASP_NEEDS_SHARED_DATA();
  const auto dir = testing::TempDir("draft_bad");
  RobotInitOptions o;
  o.profile_path = (dir / "out.json").string();
  o.urdf_path = (dir / "missing.urdf").string();
  EXPECT_EQ(testing::ErrorOf([&] { DraftRobotProfile(o); }), "robot init '" + o.urdf_path + "': URDF file not found");
  o.urdf_path = (dir / "broken.urdf").string();
  testing::WriteText(o.urdf_path, "<robot name=\"x\"><link name=\"a\"></robot>");
  const std::string e = testing::ErrorOf([&] { DraftRobotProfile(o); });
  EXPECT_NE(e.find("broken.urdf"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  o.urdf_path = testing::Pr2Urdf();
  o.profile_path = (dir / "no_such_dir" / "out.json").string();
  EXPECT_NE(testing::ErrorOf([&] { DraftRobotProfile(o); }).find("output directory"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.json"));
}

}  // namespace
}  // namespace bigrasp
