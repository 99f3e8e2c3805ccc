#include "robot_setup/srdf.h"

#include <gtest/gtest.h>

#include "robot_setup/setup_test_util.h"

namespace bigrasp {
namespace {

constexpr const char* kSrdf = R"(<?xml version="1.0"?>
<robot name="toy">
  <group name="left_arm"><chain base_link="torso" tip_link="l_link7"/></group>
  <group name="left_hand"><link name="l_palm"/><link name="l_jaw_a"/><joint name="l_jaw_a_joint"/></group>
  <group name="arms"><group name="left_arm"/></group>
  <end_effector name="left_eef" parent_link="l_link7" group="left_hand" parent_group="left_arm"/>
  <disable_collisions link1="l_link1" link2="torso" reason="Adjacent"/>
  <group_state name="home" group="left_arm"><joint name="l_joint1" value="0"/></group_state>
</robot>
)";

TEST(SrdfTest, ReadsGroupsEndEffectorsAndPairs) {
  const auto dir = testing::TempDir("srdf_read");
  testing::WriteText(dir / "toy.srdf", kSrdf);
  const Srdf s = ReadSrdf((dir / "toy.srdf").string());
  EXPECT_EQ(s.robot_name, "toy");
  ASSERT_EQ(s.groups.size(), 3u);
  ASSERT_EQ(s.groups[0].chains.size(), 1u);
  EXPECT_EQ(s.groups[0].chains[0].base_link, "torso");
  EXPECT_EQ(s.groups[0].chains[0].tip_link, "l_link7");
  EXPECT_EQ(s.groups[1].links, (std::vector<std::string>{"l_palm", "l_jaw_a"}));
  EXPECT_EQ(s.groups[1].joints, (std::vector<std::string>{"l_jaw_a_joint"}));
  EXPECT_EQ(s.groups[2].subgroups, (std::vector<std::string>{"left_arm"}));
  ASSERT_EQ(s.end_effectors.size(), 1u);
  EXPECT_EQ(s.end_effectors[0].parent_link, "l_link7");
  EXPECT_EQ(s.end_effectors[0].parent_group, "left_arm");
  ASSERT_EQ(s.disabled_pairs.size(), 1u);
  EXPECT_EQ(s.disabled_pairs[0].reason, "Adjacent");
  EXPECT_NE(s.FindGroup("left_hand"), nullptr);
  EXPECT_EQ(s.FindGroup("nope"), nullptr);
}

TEST(SrdfTest, BadFilesGiveOneLineNamingTheFile) {
  const auto dir = testing::TempDir("srdf_bad");
  const std::string missing = (dir / "missing.srdf").string();
  EXPECT_EQ(testing::ErrorOf([&] { ReadSrdf(missing); }), "read srdf '" + missing + "': file not found");
  const std::string broken = (dir / "broken.srdf").string();
  testing::WriteText(broken, "<robot name=\"x\">\n<group name=\"a\">\n</robot>\n");
  const std::string e = testing::ErrorOf([&] { ReadSrdf(broken); });
  EXPECT_EQ(e.rfind("read srdf '" + broken + "': malformed XML at line ", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  const std::string noattr = (dir / "noattr.srdf").string();
  testing::WriteText(noattr, "<robot name=\"x\">\n<disable_collisions link1=\"a\"/>\n</robot>\n");
  EXPECT_EQ(testing::ErrorOf([&] { ReadSrdf(noattr); }),
            "read srdf '" + noattr + "': line 2: <disable_collisions> without attribute 'link2'");
  const std::string notrobot = (dir / "notrobot.srdf").string();
  testing::WriteText(notrobot, "<robo name=\"x\"/>\n");
  EXPECT_EQ(testing::ErrorOf([&] { ReadSrdf(notrobot); }), "read srdf '" + notrobot + "': root element must be <robot>");
}

TEST(SrdfTest, WritesPairsAndKeepsATemplate) {
  const auto dir = testing::TempDir("srdf_write");
  const std::vector<SrdfDisabledPair> pairs{{"a", "b", "Default"}, {"c", "d", "Always"}};
  WriteSrdf((dir / "new.srdf").string(), "toy", pairs);
  const Srdf fresh = ReadSrdf((dir / "new.srdf").string());
  EXPECT_EQ(fresh.robot_name, "toy");
  ASSERT_EQ(fresh.disabled_pairs.size(), 2u);
  EXPECT_EQ(fresh.disabled_pairs[1].link1, "c");
  EXPECT_EQ(fresh.disabled_pairs[1].reason, "Always");
  testing::WriteText(dir / "in.srdf", kSrdf);
  WriteSrdf((dir / "out.srdf").string(), "ignored", pairs, (dir / "in.srdf").string());
  const Srdf merged = ReadSrdf((dir / "out.srdf").string());
  EXPECT_EQ(merged.robot_name, "toy");
  EXPECT_EQ(merged.groups.size(), 3u);
  EXPECT_EQ(merged.end_effectors.size(), 1u);
  EXPECT_EQ(merged.disabled_pairs.size(), 3u);  // the template's one + two
  const std::string bad = (dir / "no_such_dir" / "x.srdf").string();
  EXPECT_EQ(testing::ErrorOf([&] { WriteSrdf(bad, "toy", pairs); }), "write srdf '" + bad + "': cannot write the file");
}

}  // namespace
}  // namespace bigrasp
