// A new user's path on the robots people have, through the CLI only: `robot init URDF [--srdf F]
// [--package-path P]` (no other flag) drafts a profile, `robot check` passes it, `plan` plans 20
// grasps on each of three shared objects with it unedited, and every stored grasp passes the
// independent re-check (query/recheck.h). The robots: PR2, YuMi and TALOS of ../shared/data (TALOS
// as upstream ships it: SRDF, package:// URIs, the package path given relative to the current
// directory) and the generated zoo of tests/data/robot_zoo.h (a legged humanoid with an SRDF, a
// rigid-hand humanoid, sliding jaws, arms joined through geometry-less links, an underactuated hand
// with abduction and wide-limit drive joints). Issue 25.
#include <gtest/gtest.h>

#include "shared_data.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "data/robot_zoo.h"
#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "query/recheck.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;
using test::Slurp;

bool Ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

// The three shared objects: a bottle, a box, a ring.
const char* const kObjects[] = {"ycb_006_mustard_bottle.obj", "ycb_003_cracker_box.obj", "car_wheel.dae"};
constexpr int kGrasps = 20;

// `robot init` with exactly `init_args` (URDF [--srdf F] [--package-path P]) run in `cwd`, then
// check, plan and re-check.
void InitCheckPlanRecheck(const std::string& robot, const std::vector<std::string>& init_args,
                          const std::string& cwd = "") {
  const std::string dir = ::testing::TempDir() + "/real_robots_" + robot;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string profile = dir + "/" + robot + ".json", db_path = dir + "/" + robot + ".db";
  std::vector<std::string> init{"robot", "init"};
  init.insert(init.end(), init_args.begin(), init_args.end());
  init.insert(init.end(), {"-o", profile});
  int status = -1;
  {
    const fs::path here = fs::current_path();
    if (!cwd.empty()) fs::current_path(cwd);
    status = test::RunBigrasp(init, dir + "/init.out", dir + "/init.err");
    fs::current_path(here);
  }
  ASSERT_TRUE(Ok(status)) << Slurp(dir + "/init.out") << Slurp(dir + "/init.err");
  const int check = test::RunBigrasp({"robot", "check", profile, "--samples", "500"}, dir + "/check.out",
                                     dir + "/check.err");
  EXPECT_TRUE(Ok(check)) << Slurp(dir + "/check.out") << Slurp(dir + "/check.err");
  {
    std::ofstream lib(dir + "/library.json");
    lib << "[";
    for (size_t i = 0; i < std::size(kObjects); ++i)
      lib << (i ? ", " : "") << "{\"path\": \"" << BIGRASP_SHARED_DATA << "/objects/" << kObjects[i] << "\"}";
    lib << "]\n";
  }
  ASSERT_TRUE(Ok(test::RunBigrasp({"plan", "--robot", profile, "--objects", dir + "/library.json", "--grasps",
                                   std::to_string(kGrasps), "--db", db_path, "--map-samples", "4000000", "--seed", "1",
                                   "--quiet"},
                                  dir + "/plan.out", dir + "/plan.err")))
      << Slurp(dir + "/plan.out") << Slurp(dir + "/plan.err");
  const db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  const RobotProfile p = RobotProfile::Load(profile);
  const RecheckOptions ro = RecheckOptions::FromRunParams(gdb.ListRuns().at(0).params_json);
  const std::vector<db::ObjectRecord> objects = gdb.ListObjects();
  ASSERT_EQ(objects.size(), std::size(kObjects));
  int passed = 0, total = 0;
  for (const db::ObjectRecord& obj : objects) {
    const std::vector<db::GraspRecord> rows = gdb.ReadGrasps(obj.id);
    EXPECT_EQ(static_cast<int>(rows.size()), kGrasps) << obj.name << ": " << Slurp(dir + "/plan.out");
    MeshLoadOptions lo;
    lo.scale = obj.scale;
    const GraspRecheck recheck(p, LoadMesh(obj.mesh_path, lo), obj, ro);
    for (const db::GraspRecord& g : rows) {
      const std::vector<std::string> problems = recheck.Check(g);
      std::string text;
      for (const auto& s : problems) text += "  " + s + "\n";
      EXPECT_TRUE(problems.empty()) << obj.name << " grasp " << g.id << ":\n" << text;
      passed += problems.empty();
      ++total;
    }
  }
  std::printf("%s: robot init -> robot check -> plan: %d of %d grasps on %zu objects pass the re-check\n",
              robot.c_str(), passed, total, std::size(kObjects));
}

TEST(RealRobots, Pr2FromRobotInitPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  InitCheckPlanRecheck("pr2", {BIGRASP_SHARED_DATA "/robots/pr2/pr2.urdf"});
}

TEST(RealRobots, YumiFromRobotInitPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  InitCheckPlanRecheck("yumi", {BIGRASP_SHARED_DATA "/robots/yumi/yumi.urdf"});
}

// TALOS as upstream ships it: the SRDF's arm groups choose the arms (its end effectors are the
// feet), meshes under package:///example-robot-data/..., the package path relative to the cwd.
TEST(RealRobots, TalosWithItsSrdfFromRobotInitPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  const std::string talos = BIGRASP_SHARED_DATA "/robots/packages/example-robot-data/robots/talos_data";
  InitCheckPlanRecheck("talos",
                       {talos + "/robots/talos_full_v2.urdf", "--srdf", talos + "/srdf/talos.srdf", "--package-path",
                        "packages"},
                       BIGRASP_SHARED_DATA "/robots");
}

void Zoo(testing::ZooRobot r) {
  const std::string name = testing::ZooRobotName(r);
  const testing::ZooFiles f = testing::WriteZooRobot(::testing::TempDir() + "/zoo_" + name, r);
  std::vector<std::string> args{f.urdf};
  if (!f.srdf.empty()) args.insert(args.end(), {"--srdf", f.srdf});
  InitCheckPlanRecheck(name, args);
}

// (Plain tests, not a parameterised suite: ctest names of those carry gtest's "# GetParam()"
// comment, which the ASan skip list could not name.)
TEST(RobotZoo, HumanoidWithSrdfPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  Zoo(testing::ZooRobot::kHumanoidSrdf);
}
TEST(RobotZoo, RigidHandHumanoidPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  Zoo(testing::ZooRobot::kHumanoidRigid);
}
TEST(RobotZoo, SlidingJawsPlanGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  Zoo(testing::ZooRobot::kSlidingJaw);
}
TEST(RobotZoo, GeometrylessLinksPlanGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  Zoo(testing::ZooRobot::kGeometrylessLinks);
}
TEST(RobotZoo, UnderactuatedHandPlansGraspsThatPassTheRecheck) {
  BIGRASP_NEEDS_SHARED_DATA();
  Zoo(testing::ZooRobot::kUnderactuated);
}

}  // namespace
}  // namespace bigrasp
