// A successful `bigrasp query --solve` end to end, as a user runs it: `plan` the bundled vase with
// the bundled ARMAR-III, `reach build` a small base map, then `query --solve` a stored grasp at an
// object pose the body reaches. The printed whole-body configuration is checked from the JSON alone
// with RobotModel's tree FK: both grasp frames where the stored grasp puts them for that object
// pose, joints within their limits, the closed fingers as stored.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/pose.h"
#include "db/grasp_db.h"
#include "kinematics/robot_profile.h"
#include "query/query.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kVase = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/vase.obj";

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

CliRun RunCli(const std::string& dir, const std::vector<std::string>& args) {
  const std::string out = dir + "/stdout.txt", err = dir + "/stderr.txt";
  const int status = test::RunBigrasp(args, out, err);
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::Slurp(out);
  r.err = test::Slurp(err);
  return r;
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

TEST(QuerySolveCli, SolvedConfigurationPutsBothHandsOnTheStoredGrasp) {
  // Per process: ctest runs tests in parallel processes.
  const std::string dir = std::string(BIGRASP_BINARY_DIR) + "/test_scratch/query_solve_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db_path = dir + "/q.db", map_path = dir + "/base.reach";

  // Two grasps without the arms map (--no-reach keeps every candidate: no map to build), and a
  // small base map (the predicate is not what this test is about: --grasp names the grasp).
  CliRun r = RunCli(dir, {"plan", "--robot", kRobot, "--object", kVase, "--grasps", "2", "--db", db_path, "--threads",
                       "2", "--seed", "3", "--no-reach", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli(dir, {"reach", "build", "--robot", kRobot, "--chain", "base", "--samples", "20000", "--cell-size", "0.1",
                "--orientation-divisions", "4", "--threads", "1", "--seed", "1", "-o", map_path, "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const RobotProfile profile = RobotProfile::Load(kRobot);
  const RobotModel& model = profile.model();
  db::GraspRecord g;
  {
    const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
    const auto object = gdb.FindObject("vase");
    ASSERT_TRUE(object.has_value());
    const std::vector<db::GraspRecord> grasps = gdb.ReadGrasps(object->id);
    ASSERT_EQ(grasps.size(), 2u);
    g = grasps.front();
  }

  // The object pose at which the body, with the platform and hip joints at zero (where the planner
  // placed the robot, docs/planner.md line 9), has its Center of Arms at the stored X_OC:
  // X_BO = X_BC(0) * X_OC^-1, by the tree FK. Written as text and read back as the CLI reads it.
  const std::vector<Pose> X_BK0 = model.ForwardKinematics(model.ZeroQ());
  const Pose X_BO_exact = X_BK0[model.LinkIndex(profile.center_of_arms_link())] * g.X_OC.ToPose().inverse();
  const Vec3 xyz = X_BO_exact.translation(), rpy = RpyFromRotation(X_BO_exact.linear());
  const std::string pose_text = Num(xyz.x()) + " " + Num(xyz.y()) + " " + Num(xyz.z()) + " " + Num(rpy.x()) + " " +
                                Num(rpy.y()) + " " + Num(rpy.z());
  const Pose X_BO = PoseFromXyzRpy(xyz, rpy);

  r = RunCli(dir, {"query", db_path, "--object", "vase", "--object-pose", pose_text, "--base-map", map_path, "--robot",
                kRobot, "--solve", "--grasp", std::to_string(g.id)});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "solved");
  EXPECT_EQ(j.at("grasp_id").get<int64_t>(), g.id);
  EXPECT_EQ(j.at("collision").at("check"), "checked");  // the database's mesh path, the vase
  EXPECT_EQ(j.at("collision").at("fingers"), "stored_closed");
  EXPECT_TRUE(j.at("collision").at("pairs").empty()) << j.at("collision").dump();

  // The printed joint map alone: every name a moving joint, actuated ones within their limits.
  std::map<std::string, double> joints = j.at("joints").get<std::map<std::string, double>>();
  VecX q = model.ZeroQ();
  JointOverrides overrides;
  std::vector<std::string> unknown;
  model.SplitJointValues(joints, &q, &overrides, &unknown);
  EXPECT_TRUE(unknown.empty()) << unknown.front();
  EXPECT_TRUE(model.WithinLimits(q, 1e-9));
  for (const Chain& chain : {profile.BaseChain(), profile.ArmsChain()})
    for (const std::string& name : chain.joint_names()) EXPECT_EQ(joints.count(name), 1u) << name;
  // The fingers closed as stored.
  for (Side side : {Side::kLeft, Side::kRight})
    for (const FingerSpec& f : profile.hand(side).fingers)
      for (const std::string& name : f.joints) {
        ASSERT_EQ(joints.count(name), 1u) << name;
        EXPECT_EQ(joints.at(name), g.joints.at(name)) << name;
      }

  // Tree FK of the printed configuration: both grasp frames on X_BO * X_OL / X_BO * X_OR within the
  // solve's tolerance (what "solved" promises), and the printed errors are these.
  const std::vector<Pose> X_BK = model.ForwardKinematics(q, overrides);
  const query::SolveOptions solve;
  const char* names[2] = {"left", "right"};
  for (int h = 0; h < 2; ++h) {
    SCOPED_TRACE(names[h]);
    const HandSpec& hand = profile.hand(h == 0 ? Side::kLeft : Side::kRight);
    const Pose X_BG = X_BK[hand.grasp_link_index] * hand.X_KG;
    const Pose X_BG_want = X_BO * (h == 0 ? g.X_OL : g.X_OR).ToPose();
    const double dp = TranslationDistance(X_BG, X_BG_want), dr = RotationAngle(X_BG, X_BG_want);
    EXPECT_LT(dp, solve.tol_position);
    EXPECT_LT(dr, solve.tol_rotation);
    // The CLI parsed the pose text as we did, so its errors are ours up to rounding.
    EXPECT_NEAR(j.at("errors").at(names[h]).at("position_m").get<double>(), dp, 1e-9);
    EXPECT_NEAR(j.at("errors").at(names[h]).at("rotation_rad").get<double>(), dr, 1e-9);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bigrasp
