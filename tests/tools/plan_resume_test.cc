// A killed `bigrasp plan` resumes without duplicates: killing the process (SIGKILL) after a few
// grasps, or interrupting it (SIGINT), and running the same command again gives the same rows as
// an uninterrupted run; and the same seed gives the same rows with 1 or 2 threads.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <csignal>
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

std::vector<db::GraspRecord> WithoutIds(std::vector<db::GraspRecord> rows) {
  for (auto& g : rows) g.id = 0;  // ids are database-local
  return rows;
}

db::ObjectRecord BoxObject(const std::string& path) {
  db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
  const auto obj = gdb.FindObject("box");
  EXPECT_TRUE(obj.has_value());
  return obj ? *obj : db::ObjectRecord{};
}

db::RunObjectStats BoxStats(const std::string& path) {
  db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
  const auto obj = gdb.FindObject("box");
  for (const auto& run : gdb.ListRuns())
    for (const auto& st : gdb.ReadRunStats(run.id))
      if (obj && st.object_id == obj->id) return st;
  ADD_FAILURE() << "no run_object_stats row for box in " << path;
  return {};
}

std::string ScratchDir(const std::string& name) {
  const std::string dir = std::string(BIGRASP_BINARY_DIR) + "/test_plan_resume_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(PlanResume, SigintThenResumeGivesTheUninterruptedRows) {
  const std::string dir = ScratchDir("sigint");
  const std::string ref = dir + "/ref.db";
  ASSERT_EQ(RunBigrasp(PlanArgs(ref)), 0);
  const std::vector<db::GraspRecord> want = WithoutIds(Rows(ref));
  ASSERT_EQ(want.size(), 6u);
  const std::string path = dir + "/interrupted.db";
  std::vector<std::string> args = PlanArgs(path);
  args.push_back("--debug-interrupt-after");  // the real SIGINT handler, raised after 2 grasps
  args.push_back("2");
  const int is = RunBigrasp(args);
  ASSERT_TRUE(WIFEXITED(is));
  EXPECT_EQ(WEXITSTATUS(is), 130);
  EXPECT_EQ(BoxObject(path).status, db::ObjectStatus::kInterrupted);
  const std::vector<db::GraspRecord> part = WithoutIds(Rows(path));
  ASSERT_GE(part.size(), 2u);
  ASSERT_LT(part.size(), want.size());
  for (size_t i = 0; i < part.size(); ++i) EXPECT_TRUE(part[i] == want[i]) << "row " << i;
  ASSERT_EQ(RunBigrasp(PlanArgs(path)), 0);
  EXPECT_EQ(BoxObject(path).status, db::ObjectStatus::kDone);
  const std::vector<db::GraspRecord> got = WithoutIds(Rows(path));
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(got[i] == want[i]) << "row " << i;
  const db::RunObjectStats a = BoxStats(path), b = BoxStats(ref);
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.valid_grasps, b.valid_grasps);
  EXPECT_EQ(a.bimanual_candidates, b.bimanual_candidates);
  EXPECT_EQ(a.bimanual_hypotheses, b.bimanual_hypotheses);
}

// The counters are checkpointed (every second; here after every attempt) through the grasp
// writer's queue, after the grasps before them: a SIGKILL resumes from the last committed
// checkpoint, redoes the attempts after it (grasps already stored there are skipped), and ends
// with the rows AND counters of an uninterrupted run.
TEST(PlanResume, SigkillAfterACheckpointResumesWithExactCounters) {
  const std::string dir = ScratchDir("checkpoint");
  auto args = [&](const std::string& db) {
    std::vector<std::string> a = PlanArgs(db);
    for (size_t i = 0; i + 1 < a.size(); ++i)
      if (a[i] == "--grasps") a[i + 1] = "80";
    a.push_back("--debug-checkpoint-interval");
    a.push_back("0");
    return a;
  };
  const std::string ref = dir + "/ref.db";
  ASSERT_EQ(RunBigrasp(args(ref)), 0);
  const std::string path = dir + "/killed.db";
  std::vector<std::string> kill_args = args(path);
  kill_args.push_back("--debug-kill-after");
  kill_args.push_back("60");
  const int ks = RunBigrasp(kill_args);
  ASSERT_TRUE(WIFSIGNALED(ks) && WTERMSIG(ks) == SIGKILL);
  EXPECT_EQ(BoxObject(path).status, db::ObjectStatus::kRunning);  // a kill cannot set a status
  const db::RunObjectStats checkpoint = BoxStats(path);
  EXPECT_NE(checkpoint.extra_json.find("\"stop\":\"checkpoint\""), std::string::npos) << checkpoint.extra_json;
  EXPECT_GT(checkpoint.attempts, 0);
  {
    // The checkpoint covers attempts [0, next_attempt) and the grasps below it exactly.
    db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
    db::GraspFilter below;
    below.object_id = BoxObject(path).id;
    below.attempt_below = checkpoint.attempts;  // runs start at attempt 0
    EXPECT_EQ(gdb.CountGrasps(below), checkpoint.valid_grasps);
  }
  ASSERT_EQ(RunBigrasp(args(path)), 0);
  EXPECT_EQ(BoxObject(path).status, db::ObjectStatus::kDone);
  const std::vector<db::GraspRecord> want = WithoutIds(Rows(ref)), got = WithoutIds(Rows(path));
  ASSERT_EQ(got.size(), 80u);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(got[i] == want[i]) << "row " << i;
  const db::RunObjectStats a = BoxStats(path), b = BoxStats(ref);
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.valid_grasps, b.valid_grasps);
  EXPECT_EQ(a.bimanual_candidates, b.bimanual_candidates);
  EXPECT_EQ(a.bimanual_hypotheses, b.bimanual_hypotheses);
  EXPECT_EQ(a.cluster_count, b.cluster_count);
}

TEST(PlanCli, BadArgumentsGiveOneErrorLine) {
  EXPECT_NE(RunBigrasp({"plan", "--robot", kRobot, "--object", "/nonexistent.obj", "--db", "/tmp/x.db", "--quiet"}), 0);
  EXPECT_NE(RunBigrasp({"plan", "--robot", kRobot, "--object", kObject, "--db", "/tmp/x.db", "--grasps", "0"}), 0);
  EXPECT_NE(RunBigrasp({"plan", "--bogus"}), 0);
}

}  // namespace
}  // namespace bigrasp
