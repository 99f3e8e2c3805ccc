// bigrasp validate (issue 28; physics/grasp_physics.h): grasps of the bundled robot planned on the
// bundled box and vase, checked in MuJoCo with 1 and 2 threads (identical verdicts), rerun (nothing
// changes), the hands-off negative control (the check can fail), bad arguments.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "db/digest.h"
#include "db/grasp_db.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;
using test::RunBigrasp;
using test::Slurp;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";

int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1000 - WTERMSIG(status); }

std::string Dir() {
  const std::string d = std::string(BIGRASP_BINARY_DIR) + "/test_validate/" +
                        ::testing::UnitTest::GetInstance()->current_test_info()->name();
  static std::set<std::string> made;
  if (made.insert(d).second) {
    fs::remove_all(d);
    fs::create_directories(d);
  }
  return d;
}

struct CliRun {
  int code = 0;
  std::string out, err;
};
CliRun Bigrasp(const std::vector<std::string>& args, const std::string& tag) {
  const std::string out = Dir() + "/" + tag + ".out", err = Dir() + "/" + tag + ".err";
  const int st = RunBigrasp(args, out, err);
  return {ExitCode(st), Slurp(out), Slurp(err)};
}

// 12 grasps each on the bundled box and vase (no reachability map: the grasps' kinematics only).
std::string PlanBoxAndVase() {
  const std::string lib = Dir() + "/library", db = Dir() + "/plan.db";
  fs::create_directories(lib);
  for (const char* o : {"box.obj", "vase.obj"})
    fs::copy_file(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/" + o, lib + "/" + o,
                  fs::copy_options::overwrite_existing);
  const CliRun r = Bigrasp({"plan", "--robot", kRobot, "--objects", lib, "--grasps", "12", "--db", db, "--threads", "2",
                         "--seed", "4", "--no-reach", "--quiet"},
                        "plan");
  EXPECT_EQ(r.code, 0) << r.err;
  return db;
}

std::string Digest(const std::string& path) {
  return db::FormatDigest(db::ContentDigest(db::GraspDb::Open(path, db::OpenMode::kReadOnly)));
}

// "<db>: H of N grasps hold under '<protocol>'" -> {H, N} of the last such line. (Plain parsing:
// std::regex trips gcc 12's -Wmaybe-uninitialized in the ASan build, which -Werror makes fatal.)
std::pair<int, int> Held(const std::string& out) {
  const size_t tail = out.rfind(" grasps hold under '");
  if (tail == std::string::npos) return {-1, -1};
  const size_t colon = out.rfind(": ", tail);
  if (colon == std::string::npos) return {-1, -1};
  int held = -1, total = -1;
  if (std::sscanf(out.c_str() + colon, ": %d of %d grasps hold under", &held, &total) != 2) return {-1, -1};
  return {held, total};
}

TEST(ValidateCli, OneAndTwoThreadsGiveIdenticalVerdictsAndARerunChangesNothing) {
  const std::string planned = PlanBoxAndVase();
  const std::string a = Dir() + "/a.db", b = Dir() + "/b.db";
  fs::copy_file(planned, a);
  fs::copy_file(planned, b);
  const CliRun one = Bigrasp({"validate", a, "--robot", kRobot, "--threads", "1"}, "one");
  ASSERT_EQ(one.code, 0) << one.err;
  const CliRun two = Bigrasp({"validate", b, "--robot", kRobot, "--threads", "2"}, "two");
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(Held(one.out).second, 24) << one.out;
  EXPECT_EQ(Digest(a), Digest(b));
  EXPECT_NE(Digest(a), Digest(planned));  // the verdicts are in the digest
  const std::string before = Digest(a);
  const CliRun again = Bigrasp({"validate", a, "--robot", kRobot}, "again");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("0 of 0 grasps hold under 'dexgraspbench' (24 already validated, skipped)"),
            std::string::npos)
      << again.out;
  EXPECT_EQ(Digest(a), before);
  // At the default density (200 kg/m^3: the box weighs 14.4 kg, the vase 4.8 kg) 1 of 24 hold
  // (docs/physics.md, "Results"); the target share is for DexGraspBench's 0.1 kg objects:
  const std::string c = Dir() + "/c.db";
  fs::copy_file(planned, c);
  const CliRun light = Bigrasp({"validate", c, "--robot", kRobot, "--mass", "0.1"}, "light");
  ASSERT_EQ(light.code, 0) << light.err;
  const auto [held, total] = Held(light.out);
  EXPECT_EQ(total, 24);
  EXPECT_GE(held, 0.85 * total) << light.out;  // measured 21 of 24 (box 10 of 12, vase 11 of 12)
  std::printf("bundled robot on the bundled box and vase: %d of %d grasps hold\n", held, total);
}

TEST(ValidateCli, HandsBackedOff5cmDoNotHold) {
  const std::string db = PlanBoxAndVase();
  const CliRun r = Bigrasp({"validate", db, "--robot", kRobot, "--protocol", "hands-off-5cm"}, "off");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto [held, total] = Held(r.out);
  EXPECT_EQ(total, 24) << r.out;
  EXPECT_LE(held, 1) << r.out;  // <= 5 %: measured 0 of 24
  // Its verdicts are stored under their own protocol; the default protocol has none yet.
  const db::GraspDb g = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
  EXPECT_EQ(g.ReadPhysics(std::nullopt, "hands-off-5cm").size(), 24u);
  EXPECT_TRUE(g.ReadPhysics(std::nullopt, "dexgraspbench").empty());
}

TEST(ValidateCli, PlanValidateStoresOnlyGraspsThatHold) {
  const std::string lib = Dir() + "/library", db = Dir() + "/validated.db";
  fs::create_directories(lib);
  for (const char* o : {"box.obj", "vase.obj"})
    fs::copy_file(std::string(BIGRASP_SOURCE_DIR) + "/data/objects/" + o, lib + "/" + o,
                  fs::copy_options::overwrite_existing);
  const CliRun plan = Bigrasp({"plan", "--robot", kRobot, "--objects", lib, "--grasps", "12", "--db", db, "--threads",
                               "2", "--seed", "4", "--no-reach", "--validate", "--validate-mass", "0.1"},
                              "plan_validate");
  ASSERT_EQ(plan.code, 0) << plan.err;
  // The funnel counts the grasps the check dropped (measured: 3 of 27 finished grasps).
  int64_t dropped = 0;
  {
    const db::GraspDb g = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
    for (const db::RunRecord& r : g.ListRuns())
      for (const db::RunObjectStats& st : g.ReadRunStats(r.id)) {
        const size_t at = st.extra_json.find("\"physics_dropped\":");
        if (at != std::string::npos) dropped += std::stoll(st.extra_json.substr(at + 18));
      }
    EXPECT_EQ(g.CountGrasps(), 24);
  }
  EXPECT_GE(dropped, 1);
  EXPECT_NE(plan.err.find("did not hold in physics (--validate)"), std::string::npos) << plan.err;
  // The verdicts are stored with the grasps: one per grasp, each holding.
  std::vector<db::PhysicsRecord> stored;
  {
    const db::GraspDb g = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
    stored = g.ReadPhysics(std::nullopt, "dexgraspbench");
  }
  ASSERT_EQ(stored.size(), 24u);
  for (const db::PhysicsRecord& r : stored) EXPECT_TRUE(r.holds) << r.grasp_id;
  // So `validate` has nothing left to do, and with --force recomputes the same verdicts.
  const CliRun again = Bigrasp({"validate", db, "--robot", kRobot, "--mass", "0.1"}, "again");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("(24 already validated, skipped)"), std::string::npos) << again.out;
  const CliRun v = Bigrasp({"validate", db, "--robot", kRobot, "--mass", "0.1", "--force"}, "after");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_EQ(Held(v.out), std::make_pair(24, 24)) << v.out;
  const db::GraspDb g = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
  EXPECT_EQ(g.ReadPhysics(std::nullopt, "dexgraspbench"), stored);  // plan --validate's verdicts are validate's
}

// query --holds: the reachable grasps that held, exactly; db report: the share per object.
TEST(ValidateCli, QueryHoldsAndReportReadTheVerdicts) {
  const std::string planned = PlanBoxAndVase();
  const std::string db = Dir() + "/q.db", map = Dir() + "/base.reach";
  fs::copy_file(planned, db);
  CliRun r = Bigrasp({"reach", "build", "--robot", kRobot, "--chain", "base", "--samples", "20000", "--cell-size", "0.1",
                      "--orientation-divisions", "4", "--threads", "1", "--seed", "1", "-o", map, "--quiet"},
                     "reach");
  ASSERT_EQ(r.code, 0) << r.err;
  auto query = [&](bool holds, const std::string& tag) {
    std::vector<std::string> args = {"query", db, "--object", "vase", "--object-pose", "0.6 0 0.4 0 0 0",
                                     "--base-map", map, "--robot", kRobot, "--free-xy", "--top", "0",
                                     "--format", "json"};
    if (holds) args.push_back("--holds");
    return Bigrasp(args, tag);
  };
  // Before any verdict: one error line naming the object.
  r = query(true, "holds_none");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("object 'vase' has no physics verdicts under 'dexgraspbench'"), std::string::npos) << r.err;
  // The default density: few of the vase's grasps hold (measured 0 of 12), so the filter shows.
  r = Bigrasp({"validate", db, "--robot", kRobot}, "validate");
  ASSERT_EQ(r.code, 0) << r.err;
  std::set<int64_t> holding;
  for (const db::PhysicsRecord& p : db::GraspDb::Open(db, db::OpenMode::kReadOnly).ReadPhysics(std::nullopt))
    if (p.holds) holding.insert(p.grasp_id);
  const CliRun all = query(false, "all"), held = query(true, "held");
  ASSERT_EQ(all.code, 0) << all.err;
  ASSERT_EQ(held.code, 0) << held.err;
  auto ids = [](const std::string& json_text) {  // every "grasp_id": N of the query's JSON
    std::set<int64_t> out;
    const std::string key = "\"grasp_id\":";
    for (size_t at = json_text.find(key); at != std::string::npos; at = json_text.find(key, at + 1))
      out.insert(std::stoll(json_text.substr(at + key.size())));
    return out;
  };
  std::set<int64_t> expected;
  for (int64_t g : ids(all.out))
    if (holding.count(g)) expected.insert(g);
  EXPECT_FALSE(ids(all.out).empty()) << all.out;
  EXPECT_EQ(ids(held.out), expected);
  EXPECT_NE(ids(held.out), ids(all.out));  // some reachable grasp did not hold
  r = Bigrasp({"db", "report", db}, "report");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("physics 'dexgraspbench': vase: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("physics 'dexgraspbench': box: "), std::string::npos) << r.out;
}

TEST(ValidateCli, BadArgumentsGetOneErrorLine) {
  const std::string notdb = Dir() + "/not.db";
  std::ofstream(notdb) << "not a database";
  CliRun r = Bigrasp({"validate", notdb, "--robot", kRobot}, "notdb");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("not.db"), std::string::npos) << r.err;
  const std::string db = Dir() + "/empty.db";
  db::GraspDb::Open(db, db::OpenMode::kCreate);
  r = Bigrasp({"validate", db, "--robot", kRobot, "--protocol", "gentle"}, "protocol");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("unknown physics protocol 'gentle' (known: dexgraspbench, dexgraspbench-full, hands-off-5cm)"),
            std::string::npos)
      << r.err;
  r = Bigrasp({"validate", db, "--robot", kRobot, "--object", "teapot"}, "object");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("has no object named 'teapot'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bigrasp
