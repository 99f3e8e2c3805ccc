// `bigrasp robot init` as a user runs it (subprocess of build/bigrasp): exit codes and messages.
#include <gtest/gtest.h>

#include "shared_data.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "kinematics/robot_profile.h"
#include "robot_setup/setup_test_util.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

CliRun RobotInit(const std::string& dir, const std::vector<std::string>& args) {
  std::vector<std::string> full{"robot", "init"};
  full.insert(full.end(), args.begin(), args.end());
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const int status = test::RunBigrasp(full, out, err);
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;  // -1: killed by a signal (a crash)
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Exactly one line on stderr, "bigrasp: error: ..." containing `needle`.
void ExpectOneErrorLine(const CliRun& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("bigrasp: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

TEST(RobotInitCliTest, BadInputGivesOneErrorLine) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string dir = testing::TempDir("cli_bad").string();
  const std::string out = dir + "/out.json";
  ExpectOneErrorLine(RobotInit(dir, {dir + "/missing.urdf", "-o", out}), dir + "/missing.urdf': URDF file not found");
  testing::WriteText(dir + "/broken.urdf", "<robot name=\"x\"><link name=\"a\"><joint></robot>");
  ExpectOneErrorLine(RobotInit(dir, {dir + "/broken.urdf", "-o", out}), "broken.urdf");
  testing::WriteText(dir + "/one_arm.urdf", testing::ToyUrdf({{"a_", 0, 0}}));
  ExpectOneErrorLine(RobotInit(dir, {dir + "/one_arm.urdf", "-o", out}), "found 0 arm candidates");
  testing::WriteText(dir + "/no_mesh.urdf",
                     "<robot name=\"x\"><link name=\"a\"><collision><geometry><mesh filename=\"gone.stl\"/>"
                     "</geometry></collision></link></robot>");
  ExpectOneErrorLine(RobotInit(dir, {dir + "/no_mesh.urdf", "-o", out}), "gone.stl");
  ExpectOneErrorLine(RobotInit(dir, {testing::YumiUrdf(), "-o", out, "--arms", "yumi_link_1_l"}),
                     "--arms needs exactly two link names");
  ExpectOneErrorLine(RobotInit(dir, {testing::YumiUrdf(), "-o", out, "--srdf", dir + "/none.srdf"}),
                     "none.srdf': file not found");
  EXPECT_FALSE(std::filesystem::exists(out));
  // CLI11's own argument errors (here: no -o) exit non-zero without running anything.
  const CliRun no_output = RobotInit(dir, {testing::YumiUrdf()});
  EXPECT_NE(no_output.exit_code, 0);
  EXPECT_NE(no_output.err.find("--output is required"), std::string::npos) << no_output.err;
}

TEST(RobotInitCliTest, WritesALoadableDraftAndReports) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string dir = testing::TempDir("cli_ok").string();
  const std::string out = dir + "/yumi.json";
  const CliRun r = RobotInit(dir, {testing::YumiUrdf(), "-o", out, "--samples", "200"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* line : {"center_of_arms_link = 'yumi_body'", "left/right: names and geometry agree",
                           "collision: 21 links with geometry", "Adjacent ", "timing: ", "wrote "}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
  const RobotProfile p = RobotProfile::Load(out);
  EXPECT_TRUE(p.Check().empty());
  EXPECT_EQ(p.arm(Side::kLeft).root_link, "yumi_link_1_l");
}

}  // namespace
}  // namespace bigrasp
