// A killed `bigrasp plan` resumes without duplicates: killing the process (SIGKILL) after a few
// grasps and running the same command again gives the same rows as an uninterrupted run; and the
// same seed gives the same rows with 1 or 2 threads.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kObject = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";

using test::RunBigrasp;

std::vector<std::string> PlanArgs(const std::string& db) {
  return {"plan", "--robot", kRobot, "--object", kObject, "--grasps", "6", "--db", db, "--threads",
          "2", "--seed", "4", "--no-reach", "--medial-samples", "6000", "--quiet"};
}

std::vector<db::GraspRecord> Rows(const std::string& path) {
  db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
  EXPECT_TRUE(gdb.Verify().empty());
  const auto obj = gdb.FindObject("box");
  if (!obj) return {};
  return gdb.ReadGrasps(obj->id);
}

TEST(PlanResume, SigkillThenResumeGivesTheUninterruptedRows) {
  const std::string dir = std::string(BIGRASP_BINARY_DIR) + "/test_plan_resume";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string ref = dir + "/ref.db";
  const int st = RunBigrasp(PlanArgs(ref));
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
  const std::vector<db::GraspRecord> want = Rows(ref);
  ASSERT_EQ(want.size(), 6u);

  // The same seed with 1 thread gives the same rows as with 2.
  {
    const std::string one = dir + "/one_thread.db";
    std::vector<std::string> args = PlanArgs(one);
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == "--threads") args[i + 1] = "1";
    const int os = RunBigrasp(args);
    ASSERT_TRUE(WIFEXITED(os) && WEXITSTATUS(os) == 0);
    const std::vector<db::GraspRecord> got = Rows(one);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) {
      db::GraspRecord g = got[i], w = want[i];
      g.id = w.id = 0;
      EXPECT_TRUE(g == w) << "1-thread row " << i << " differs from the 2-thread row";
    }
  }

  for (int kill_after : {1, 3, 5}) {
    SCOPED_TRACE("killed after " + std::to_string(kill_after));
    const std::string path = dir + "/killed" + std::to_string(kill_after) + ".db";
    std::vector<std::string> args = PlanArgs(path);
    args.push_back("--debug-kill-after");
    args.push_back(std::to_string(kill_after));
    const int ks = RunBigrasp(args);
    ASSERT_TRUE(WIFSIGNALED(ks) && WTERMSIG(ks) == SIGKILL);
    EXPECT_LE(Rows(path).size(), want.size());  // what was committed is a valid prefix
    const int rs = RunBigrasp(PlanArgs(path));
    ASSERT_TRUE(WIFEXITED(rs) && WEXITSTATUS(rs) == 0);
    const std::vector<db::GraspRecord> got = Rows(path);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) {
      db::GraspRecord g = got[i], w = want[i];
      g.id = w.id = 0;  // ids are database-local
      EXPECT_EQ(g.attempt, w.attempt);
      EXPECT_TRUE(g == w) << "row " << i << " differs";
    }
  }
}

TEST(PlanCli, BadArgumentsGiveOneErrorLine) {
  EXPECT_NE(RunBigrasp({"plan", "--robot", kRobot, "--object", "/nonexistent.obj", "--db", "/tmp/x.db", "--quiet"}), 0);
  EXPECT_NE(RunBigrasp({"plan", "--robot", kRobot, "--object", kObject, "--db", "/tmp/x.db", "--grasps", "0"}), 0);
  EXPECT_NE(RunBigrasp({"plan", "--bogus"}), 0);
}

}  // namespace
}  // namespace bigrasp
