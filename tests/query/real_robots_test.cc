// A new user's path on the real robots in ../shared/data, through the CLI only: `robot init` drafts
// a profile from the URDF, `robot check` passes it, `plan` plans 20 grasps with it unedited, and
// every stored grasp passes the independent re-check (query/recheck.h).
#include <gtest/gtest.h>

#include "shared_data.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "query/recheck.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

using test::Slurp;

bool Ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

void InitCheckPlanRecheck(const std::string& robot, const std::string& urdf, const std::string& object, int grasps) {
  namespace fs = std::filesystem;
  const std::string dir = ::testing::TempDir() + "/real_robots_" + robot;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string profile = dir + "/" + robot + ".json", db_path = dir + "/" + robot + ".db";
  ASSERT_TRUE(Ok(test::RunBigrasp({"robot", "init", urdf, "-o", profile}, dir + "/init.out", dir + "/init.err")))
      << Slurp(dir + "/init.out") << Slurp(dir + "/init.err");
  const int check = test::RunBigrasp({"robot", "check", profile, "--samples", "500"}, dir + "/check.out",
                                     dir + "/check.err");
  EXPECT_TRUE(Ok(check)) << Slurp(dir + "/check.out") << Slurp(dir + "/check.err");
  ASSERT_TRUE(Ok(test::RunBigrasp({"plan", "--robot", profile, "--object", object, "--grasps", std::to_string(grasps),
                                   "--db", db_path, "--map-samples", "4000000", "--seed", "1", "--quiet"},
                                  dir + "/plan.out", dir + "/plan.err")))
      << Slurp(dir + "/plan.out") << Slurp(dir + "/plan.err");
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  const db::ObjectRecord obj = gdb.ListObjects().at(0);
  const std::vector<db::GraspRecord> rows = gdb.ReadGrasps(obj.id);
  ASSERT_EQ(static_cast<int>(rows.size()), grasps) << Slurp(dir + "/plan.out");
  const RobotProfile p = RobotProfile::Load(profile);
  MeshLoadOptions lo;
  lo.scale = obj.scale;
  const GraspRecheck recheck(p, LoadMesh(obj.mesh_path, lo), obj,
                             RecheckOptions::FromRunParams(gdb.ListRuns().at(0).params_json));
  int passed = 0;
  for (const db::GraspRecord& g : rows) {
    const std::vector<std::string> problems = recheck.Check(g);
    std::string text;
    for (const auto& s : problems) text += "  " + s + "\n";
    EXPECT_TRUE(problems.empty()) << "grasp " << g.id << ":\n" << text;
    passed += problems.empty();
  }
  std::printf("%s: robot init -> robot check -> plan: %d of %zu grasps pass the re-check\n", robot.c_str(), passed,
              rows.size());
}

TEST(RealRobots, Pr2FromRobotInitPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  InitCheckPlanRecheck("pr2", BIGRASP_SHARED_DATA "/robots/pr2/pr2.urdf",
                       BIGRASP_SHARED_DATA "/objects/ycb_006_mustard_bottle.obj", 20);
}

TEST(RealRobots, YumiFromRobotInitPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  InitCheckPlanRecheck("yumi", BIGRASP_SHARED_DATA "/robots/yumi/yumi.urdf",
                       BIGRASP_SHARED_DATA "/objects/ycb_006_mustard_bottle.obj", 20);
}

}  // namespace
}  // namespace bigrasp
