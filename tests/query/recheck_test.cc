// The independent re-check of stored grasps (query/recheck.h) on grasps planned through the CLI
// for a real robot with a coupled gripper (YuMi: prismatic jaw + mimic twin), and proof that it
// catches what it claims to check.
#include "query/recheck.h"

#include <gtest/gtest.h>

#include "shared_data.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <sqlite3.h>
#include <unistd.h>

#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

using test::Slurp;

struct Planned {
  std::string profile_path, db_path, error;
  std::unique_ptr<RobotProfile> profile;
  db::ObjectRecord object;
  std::vector<db::GraspRecord> grasps;
  std::unique_ptr<GraspRecheck> recheck;
};

const Planned& YumiMustard() {
  static const Planned p = [] {
    Planned r;
    namespace fs = std::filesystem;
    // One folder per process: ctest runs this binary's tests as parallel processes.
    const std::string dir = ::testing::TempDir() + "/recheck_test_" + std::to_string(::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
    r.profile_path = BIGRASP_SOURCE_DIR "/tests/data/robots/yumi.json";
    r.db_path = dir + "/yumi.db";
    const int status = test::RunBigrasp(
        {"plan", "--robot", r.profile_path, "--object", BIGRASP_SHARED_DATA "/objects/ycb_006_mustard_bottle.obj",
         "--grasps", "20", "--db", r.db_path, "--map-samples", "2000000", "--seed", "3", "--quiet"},
        dir + "/plan.out", dir + "/plan.err");
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      r.error = "plan failed: " + Slurp(dir + "/plan.err");
      return r;
    }
    r.profile = std::make_unique<RobotProfile>(RobotProfile::Load(r.profile_path));
    const db::GraspDb gdb = db::GraspDb::Open(r.db_path, db::OpenMode::kReadOnly);
    r.object = gdb.ListObjects().at(0);
    r.grasps = gdb.ReadGrasps(r.object.id);
    MeshLoadOptions lo;
    lo.scale = r.object.scale;
    const RecheckOptions ro = RecheckOptions::FromRunParams(gdb.ListRuns().at(0).params_json);
    r.recheck = std::make_unique<GraspRecheck>(*r.profile, LoadMesh(r.object.mesh_path, lo), r.object, ro);
    return r;
  }();
  return p;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

TEST(GraspRecheck, YumiGraspsPlannedThroughTheCliPass) {
  BIGRASP_NEEDS_SHARED_DATA();
  const Planned& p = YumiMustard();
  ASSERT_TRUE(p.error.empty()) << p.error;
  ASSERT_EQ(p.grasps.size(), 20u);
  int self_centred = 0;
  for (const db::GraspRecord& g : p.grasps) {
    SCOPED_TRACE("grasp " + std::to_string(g.id));
    const std::vector<std::string> problems = p.recheck->Check(g);
    EXPECT_TRUE(problems.empty()) << Join(problems);
    // The mimic jaw is stored on its own; adaptive closing lets the two jaws stop apart.
    ASSERT_TRUE(g.joints.count("gripper_l_joint_m") && g.joints.count("gripper_r_joint_m"));
    self_centred += std::abs(g.joints.at("gripper_l_joint") - g.joints.at("gripper_l_joint_m")) > 1e-4;
    self_centred += std::abs(g.joints.at("gripper_r_joint") - g.joints.at("gripper_r_joint_m")) > 1e-4;
    int left = 0, right = 0;
    for (const auto& c : g.contacts) (c.hand == 'L' ? left : right)++;
    EXPECT_GE(left, 1);
    EXPECT_GE(right, 1);
  }
  std::printf("YuMi on the mustard bottle: %d of %zu closed grippers with their jaws stopped apart\n", self_centred,
              2 * p.grasps.size());
  EXPECT_GT(self_centred, 0) << "no gripper self-centred: are the jaws still coupled?";
}

// Each check can fail: a row changed in one respect is reported for that respect.
TEST(GraspRecheck, CatchesWhatItChecks) {
  BIGRASP_NEEDS_SHARED_DATA();
  const Planned& p = YumiMustard();
  ASSERT_TRUE(p.error.empty()) << p.error;
  ASSERT_FALSE(p.grasps.empty());
  const db::GraspRecord& g0 = p.grasps.front();
  ASSERT_TRUE(p.recheck->Check(g0).empty());
  auto expect_problem = [&](const db::GraspRecord& g, const std::string& what) {
    const std::vector<std::string> problems = p.recheck->Check(g);
    bool found = false;
    for (const auto& s : problems) found = found || s.find(what) != std::string::npos;
    EXPECT_TRUE(found) << "expected a problem containing '" << what << "', got:\n" << Join(problems);
  };
  {
    db::GraspRecord g = g0;
    g.joints.at("yumi_joint_4_l") += 0.01;  // an arm joint
    expect_problem(g, "right grasp frame");
  }
  {
    db::GraspRecord g = g0;
    // The mimic jaw of the hand with a contact on it moved open by 5 mm: its contact is off the jaw.
    std::string link;
    for (const auto& c : g.contacts)
      if (c.link.find("finger_l") != std::string::npos) link = c.link;
    ASSERT_FALSE(link.empty());
    const std::string joint = link.find("gripper_l") != std::string::npos ? "gripper_l_joint_m" : "gripper_r_joint_m";
    g.joints.at(joint) += 0.005;
    expect_problem(g, "from its link posed by FK");
  }
  {
    db::GraspRecord g = g0;
    g.contacts[0].p_OQ_O += 0.005 * g.contacts[0].n_O;
    expect_problem(g, "from the object surface");
  }
  {
    db::GraspRecord g = g0;
    g.epsilon += 0.01;
    expect_problem(g, "epsilon recomputed");
  }
  {
    db::GraspRecord g = g0;
    g.joints.erase("gripper_r_joint");
    expect_problem(g, "is not stored");
  }
  {
    db::GraspRecord g = g0;
    g.joints["no_such_joint"] = 0.0;
    expect_problem(g, "not a moving joint");
  }
  {
    db::GraspRecord g = g0;
    g.joints.at("gripper_l_joint") = 0.03;  // beyond its 0.025 m limit
    expect_problem(g, "outside its limits");
  }
  {
    db::GraspRecord g = g0;
    std::vector<db::ContactRecord> kept;
    for (const auto& c : g.contacts)
      if (c.hand == 'L') kept.push_back(c);
    g.contacts = kept;
    expect_problem(g, "one hand only");
  }
}

// The same through the CLI (`bigrasp db recheck`): ok on the planned rows, one line per problem and
// exit 1 on a copy whose epsilon was changed behind the planner's back.
TEST(GraspRecheck, DbRecheckCli) {
  BIGRASP_NEEDS_SHARED_DATA();
  const Planned& p = YumiMustard();
  ASSERT_TRUE(p.error.empty()) << p.error;
  const std::string dir = std::filesystem::path(p.db_path).parent_path().string();
  int s = test::RunBigrasp({"db", "recheck", p.db_path, "--robot", p.profile_path}, dir + "/recheck.out",
                           dir + "/recheck.err");
  EXPECT_TRUE(WIFEXITED(s) && WEXITSTATUS(s) == 0) << Slurp(dir + "/recheck.out") << Slurp(dir + "/recheck.err");
  EXPECT_NE(Slurp(dir + "/recheck.out").find("20 of 20 grasps pass the re-check"), std::string::npos)
      << Slurp(dir + "/recheck.out");
  const std::string copy = dir + "/edited.db";
  std::filesystem::copy_file(p.db_path, copy, std::filesystem::copy_options::overwrite_existing);
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(copy.c_str(), &h), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(h, "UPDATE grasps SET epsilon = epsilon + 0.01 WHERE id = (SELECT MIN(id) FROM grasps)",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(h);
  }
  s = test::RunBigrasp({"db", "recheck", copy, "--robot", p.profile_path}, dir + "/recheck2.out", dir + "/recheck2.err");
  EXPECT_TRUE(WIFEXITED(s) && WEXITSTATUS(s) == 1);
  const std::string out = Slurp(dir + "/recheck2.out");
  EXPECT_NE(out.find("epsilon recomputed"), std::string::npos) << out;
  EXPECT_NE(out.find("19 of 20 grasps pass the re-check"), std::string::npos) << out;
}

}  // namespace
}  // namespace bigrasp

namespace bigrasp {
namespace {

// The friction model comes from the run's params in both layouts: "wrench": {...} (planner
// revision >= 1) and the older top-level keys; a run with mu 0.4 is re-checked with mu 0.4.
TEST(GraspRecheck, FrictionModelIsReadFromBothParamLayouts) {
  const RecheckOptions now = RecheckOptions::FromRunParams(
      R"({"wrench": {"mu": 0.4, "cone_edges": 6}, "ik": {"tol_position": 2e-4, "tol_rotation": 2e-3}})");
  EXPECT_EQ(now.mu, 0.4);
  EXPECT_EQ(now.cone_edges, 6);
  EXPECT_DOUBLE_EQ(now.tol_position, 3e-4);
  const RecheckOptions old = RecheckOptions::FromRunParams(R"({"mu": 0.3, "cone_edges": 5})");
  EXPECT_EQ(old.mu, 0.3);
  EXPECT_EQ(old.cone_edges, 5);
}

}  // namespace
}  // namespace bigrasp
