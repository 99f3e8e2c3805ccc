// `bigrasp plan` is never silent and never stuck (docs/planner.md, "Progress, funnel and budget"):
// an object no grasp can exist for ends 'exhausted' within the default budget with the reason
// naming the funnel stage; progress lines come from a timer while attempts run; Ctrl-C leaves a
// resumable 'interrupted' object; the budget decision is the same with 1 or 2 threads; a library
// run never leaves an object 'running'.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"
#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kBox = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";

using test::RunBigrasp;
using test::RunBigraspTimed;
using test::TimedLine;
using test::TimedRun;

// A fresh folder per test (ctest runs each test in its own process, maybe in parallel).
std::string Dir() {
  static const std::string dir = [] {
    const std::string d = std::string(BIGRASP_BINARY_DIR) + "/test_plan_budget/" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::string WriteMesh(const TriangleMesh& mesh, const std::string& name) {
  const std::string p = Dir() + "/" + name + ".obj";
  if (!std::filesystem::exists(p)) WriteObj(mesh, p);
  return p;
}

// A sphere of 2 m diameter: every medial sphere is thicker than the ARMAR-III hands' max grasp
// radius (0.05 m), so it has no grasp candidate.
std::string BigSphere() { return WriteMesh(MakeSphere(1.0, 3), "sphere"); }

// A cylinder 4 cm thick and 6 cm long: it has rim candidates, but there is room for one hand only;
// every IK solution of the two arms puts the hands into each other or the object (line 9).
std::string ShortCylinder() { return WriteMesh(MakeCylinder(0.02, 0.06, 32), "cylinder"); }

// A cylinder 4 cm thick and 10 cm long: the hands fit, but only some attempts find a grasp.
std::string LongerCylinder() { return WriteMesh(MakeCylinder(0.02, 0.10, 32), "cylinder10"); }

std::vector<std::string> PlanArgs(const std::string& object, const std::string& db) {
  return {"plan",    "--robot", kRobot, "--object",  object,        "--grasps", "30",
          "--db",    db,        "--threads", "2",    "--seed",      "4",        "--no-reach",
          "--medial-samples", "6000"};
}

std::vector<std::string> With(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

// args with the value of `option` replaced (CLI11 refuses an option given twice).
std::vector<std::string> Set(std::vector<std::string> args, const std::string& option, const std::string& value) {
  for (size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == option) {
      args[i + 1] = value;
      return args;
    }
  args.push_back(option);
  args.push_back(value);
  return args;
}

int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1000 - WTERMSIG(status); }

struct Stored {
  db::ObjectRecord object;
  db::RunObjectStats stats;
  nlohmann::json extra;
  std::vector<db::GraspRecord> grasps;
  bool has_stats = false;
};

Stored Read(const std::string& db_path, const std::string& name) {
  Stored s;
  db::GraspDb gdb = db::GraspDb::Open(db_path, db::OpenMode::kReadOnly);
  EXPECT_TRUE(gdb.Verify().empty()) << ::testing::PrintToString(gdb.Verify());
  const auto obj = gdb.FindObject(name);
  EXPECT_TRUE(obj.has_value()) << name;
  if (!obj) return s;
  s.object = *obj;
  for (const auto& run : gdb.ListRuns())
    for (const auto& st : gdb.ReadRunStats(run.id))
      if (st.object_id == obj->id) {
        s.stats = st;
        s.has_stats = true;
      }
  s.extra = nlohmann::json::parse(s.has_stats ? s.stats.extra_json : "{}");
  s.grasps = gdb.ReadGrasps(obj->id);
  for (auto& g : s.grasps) g.id = 0;  // ids are database-local
  return s;
}

bool IsProgressLine(const TimedLine& l, const std::string& object) {
  return l.text.rfind("plan " + object + ": ", 0) == 0 && l.text.find("; funnel: reachable ") != std::string::npos;
}

const TimedLine* FindLine(const TimedRun& r, const std::string& prefix) {
  for (const auto& l : r.err)
    if (l.text.rfind(prefix, 0) == 0) return &l;
  return nullptr;
}

TEST(PlanBudget, SphereTooThickForTheHandsEndsExhaustedWithTheReason) {
  const std::string db = Dir() + "/sphere.db";
  const TimedRun r = RunBigraspTimed(PlanArgs(BigSphere(), db));
  EXPECT_EQ(ExitCode(r.status), 4) << r.out;
  const Stored s = Read(db, "sphere");
  EXPECT_EQ(s.object.status, db::ObjectStatus::kExhausted);
  const std::string& why = s.object.error;
  EXPECT_EQ(why.rfind("0 grasp candidates (2 needed): all ", 0), 0u) << why;
  const std::string tail =
      " medial spheres with an object angle >= 120 deg are thicker than the hands' max grasp radius 0.05 m";
  EXPECT_TRUE(why.size() > tail.size() && why.compare(why.size() - tail.size(), tail.size(), tail) == 0) << why;
  EXPECT_TRUE(s.grasps.empty());
  ASSERT_TRUE(s.has_stats);
  EXPECT_EQ(s.stats.attempts, 0);
  EXPECT_EQ(s.extra.value("stop", ""), "no_candidates");
  // The summary line says it (stdout), and nothing was left running.
  EXPECT_NE(r.out.find("planned 0 grasps for sphere into " + db + " (run 1) in "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("; exhausted: " + s.object.error + "\n"), std::string::npos) << r.out;
}

TEST(PlanBudget, ObjectTheTwoHandsCannotShareEndsExhaustedAtTheClosingStage) {
  const std::string db = Dir() + "/cylinder_default.db";
  const TimedRun r = RunBigraspTimed(PlanArgs(ShortCylinder(), db));  // the default budget
  EXPECT_EQ(ExitCode(r.status), 4) << r.out;
  const Stored s = Read(db, "cylinder");
  ASSERT_TRUE(s.has_stats);
  EXPECT_EQ(s.object.status, db::ObjectStatus::kExhausted);
  EXPECT_TRUE(s.grasps.empty());
  // No grasp at all: the default patience (100 attempts in a row) ends it at exactly 100 attempts.
  EXPECT_EQ(s.stats.attempts, 100);
  EXPECT_EQ(s.extra.value("streak", 0), 100);
  EXPECT_EQ(s.extra.value("stop", ""), "patience");
  // A 4 x 6 cm cylinder has few candidates, so the (cached) closings come before the IK: the two
  // hands' closed fingers overlap on every pair, and no IK is solved at all.
  EXPECT_TRUE(s.extra.value("closing_first", false)) << s.extra.dump();
  EXPECT_EQ(s.extra["stopped_at"].value("closing", 0), 100) << s.extra.dump();
  EXPECT_GT(s.stats.bimanual_candidates, 0);  // it has candidate pairs
  EXPECT_EQ(s.extra.value("ik_solved", 0.0), 0.0);
  EXPECT_EQ(s.stats.bimanual_hypotheses, 0);
  const std::string& why = s.object.error;
  EXPECT_EQ(why.rfind("100 attempts in a row without a grasp (patience 100); 0 of 30 grasps in 100 attempts; "
                      "no attempt closed both hands on the object: ", 0),
            0u)
      << why;
  EXPECT_NE(why.find(" of " + std::to_string(s.stats.bimanual_candidates) +
                     " pairs tried closed with contacts on one hand or none, "),
            std::string::npos)
      << why;
  EXPECT_NE(why.find(" with contacts on both but the closed hands touching each other"), std::string::npos) << why;
  EXPECT_NE(r.out.find("; exhausted: " + why + "\n"), std::string::npos) << r.out;
  // Never silent: from the planning start to the end-of-run funnel line no two stderr lines are
  // more than 2 s apart (a run this short may end before the first timer line; the test below
  // runs long enough to need them).
  const TimedLine* start = FindLine(r, "planning cylinder: ");
  const TimedLine* funnel = FindLine(r, "attempts 100: ");
  ASSERT_NE(start, nullptr);
  ASSERT_NE(funnel, nullptr);
  for (size_t i = 1; i < r.err.size(); ++i) {
    if (r.err[i].t > start->t && r.err[i].t <= funnel->t) {
      EXPECT_LE(r.err[i].t - r.err[i - 1].t, 2.0) << r.err[i].text;
    }
  }
  // The end-of-run funnel line counts the "both hands closed" stage.
  EXPECT_NE(funnel->text.find("both hands closed 0 (closed hands touching "), std::string::npos) << funnel->text;
  EXPECT_NE(funnel->text.find("ik solved 0, collision-free hypotheses 0"), std::string::npos) << funnel->text;
}

// A run with no patience limit on the same object goes on until Ctrl-C: progress lines come every
// second from the timer with zero grasps, SIGINT ends it promptly as 'interrupted', and the same
// command with the default budget resumes it and ends it 'exhausted'.
TEST(PlanBudget, ProgressLinesWhileNothingIsFoundAndCtrlCLeavesItResumable) {
  const std::string db = Dir() + "/cylinder_sigint.db";
  double start = -1, interrupted_at = -1;
  std::vector<TimedLine> progress;
  const TimedRun r = RunBigraspTimed(
      With(PlanArgs(ShortCylinder(), db), {"--patience", "0"}), [&](pid_t pid, const TimedLine& l) {
        if (l.text.rfind("planning cylinder: ", 0) == 0) start = l.t;
        if (!IsProgressLine(l, "cylinder")) return;
        progress.push_back(l);
        if (progress.size() == 3 && interrupted_at < 0) {
          interrupted_at = l.t;
          kill(pid, SIGINT);
        }
      });
  EXPECT_EQ(ExitCode(r.status), 130) << r.out;
  ASSERT_GE(start, 0.0) << "no 'planning cylinder:' line";
  ASSERT_GE(progress.size(), 3u);
  // The brief: a progress line within 2 s of the planning start and then at least every 2 s (the
  // timer's period is 1 s), although no attempt ever finds a grasp.
  EXPECT_LE(progress[0].t - start, 2.0);
  for (size_t i = 1; i < progress.size(); ++i) EXPECT_LE(progress[i].t - progress[i - 1].t, 2.0) << i;
  for (const auto& l : progress) {
    EXPECT_NE(l.text.find(" 0 / 30 grasps, "), std::string::npos) << l.text;
    EXPECT_NE(l.text.find(" -> both hands 0 -> IK 0 -> collision-free 0 -> force closure 0 -> cluster 0"),
              std::string::npos)
        << l.text;
    EXPECT_NE(l.text.find("(no patience limit)"), std::string::npos) << l.text;
  }
  EXPECT_NE(r.out.find("; interrupted\n"), std::string::npos) << r.out;
  const Stored s = Read(db, "cylinder");
  ASSERT_TRUE(s.has_stats);
  EXPECT_EQ(s.object.status, db::ObjectStatus::kInterrupted);
  EXPECT_EQ(s.extra.value("stop", ""), "interrupted");
  const int64_t attempts = s.stats.attempts;
  EXPECT_GT(attempts, 0);
  EXPECT_EQ(s.extra.value("next_attempt", int64_t{0}), attempts);
  EXPECT_EQ(s.extra.value("streak", int64_t{0}), attempts);

  // The same command with the default budget resumes: the streak carries over, so it stops at
  // 100 attempts in a row without a grasp (at once if the first session already made 100).
  const TimedRun again = RunBigraspTimed(PlanArgs(ShortCylinder(), db));
  EXPECT_EQ(ExitCode(again.status), 4) << again.out;
  const Stored t = Read(db, "cylinder");
  EXPECT_EQ(t.object.status, db::ObjectStatus::kExhausted);
  EXPECT_EQ(t.stats.attempts, std::max<int64_t>(attempts, 100));
  EXPECT_NE(t.object.error.find("no attempt closed both hands on the object"), std::string::npos)
      << t.object.error;
}

// The longer cylinder gives grasps at some attempts only. A probe run with no patience limit and
// a hard cap of kProbe attempts shows which; from it the test predicts where a patience P stops
// (the first P attempts in a row without a grasp) and picks the smallest P that stops after at
// least one grasp. The runs with that patience must stop exactly there, with the probe's rows.
constexpr int kProbe = 120;

struct PatienceCase {
  uint64_t patience = 0;
  int64_t stop_attempt = -1;  // the attempt that completes P in a row without a grasp
  std::vector<db::GraspRecord> rows;  // the probe's rows up to it
};

PatienceCase ChoosePatience(const std::string& object) {
  const std::string db = Dir() + "/probe.db";
  std::filesystem::remove(db);
  EXPECT_EQ(ExitCode(RunBigrasp(With(Set(PlanArgs(object, db), "--grasps", "100000"),
                                     {"--patience", "0", "--max-attempts", std::to_string(kProbe), "--quiet"}))),
            4);
  const Stored probe = Read(db, "cylinder10");
  EXPECT_EQ(probe.stats.attempts, kProbe);
  EXPECT_EQ(probe.extra.value("stop", ""), "max_attempts");
  std::set<int64_t> hits;
  for (const auto& g : probe.grasps) hits.insert(g.attempt);
  PatienceCase c;
  for (uint64_t p = 1; p < static_cast<uint64_t>(kProbe) && c.stop_attempt < 0; ++p) {
    uint64_t streak = 0;
    size_t grasps = 0;
    for (int64_t at = 0; at < kProbe; ++at) {
      if (hits.count(at)) {
        ++grasps;
        streak = 0;
      } else if (++streak == p) {
        if (grasps >= 1) {
          c.patience = p;
          c.stop_attempt = at;
        }
        break;
      }
    }
  }
  for (const auto& g : probe.grasps)
    if (g.attempt <= c.stop_attempt) c.rows.push_back(g);
  return c;
}

std::vector<std::string> WithPatience(std::vector<std::string> args, uint64_t patience) {
  return With(Set(std::move(args), "--grasps", "100000"), {"--patience", std::to_string(patience), "--quiet"});
}

TEST(PlanBudget, SameSeedOneAndTwoThreadsGiveTheSameRowsAndTheSameExhaustedDecision) {
  const PatienceCase c = ChoosePatience(LongerCylinder());
  ASSERT_GE(c.stop_attempt, 0) << "the test object gave no grasp followed by a run without one in " << kProbe
                               << " attempts";
  Stored by_threads[2];
  for (int threads : {1, 2}) {
    const std::string db = Dir() + "/cylinder10_t" + std::to_string(threads) + ".db";
    const std::vector<std::string> args =
        Set(WithPatience(PlanArgs(LongerCylinder(), db), c.patience), "--threads", std::to_string(threads));
    EXPECT_EQ(ExitCode(RunBigrasp(args)), 4);
    by_threads[threads - 1] = Read(db, "cylinder10");
  }
  for (const Stored& s : by_threads) {
    SCOPED_TRACE("patience " + std::to_string(c.patience) + ", predicted stop at attempt " +
                 std::to_string(c.stop_attempt));
    EXPECT_EQ(s.object.status, db::ObjectStatus::kExhausted);
    EXPECT_EQ(s.stats.attempts, c.stop_attempt + 1);
    EXPECT_EQ(s.extra.value("streak", uint64_t{0}), c.patience);
    ASSERT_EQ(s.grasps.size(), c.rows.size());
    for (size_t i = 0; i < s.grasps.size(); ++i) EXPECT_TRUE(s.grasps[i] == c.rows[i]) << "row " << i;
    EXPECT_EQ(s.object.error.rfind(std::to_string(c.patience) + " attempt" + (c.patience == 1 ? "" : "s") +
                                       " in a row without a grasp (patience " + std::to_string(c.patience) +
                                       "); " + std::to_string(c.rows.size()) + " of 100000 grasps in " +
                                       std::to_string(c.stop_attempt + 1) + " attempts; ",
                                   0),
              0u)
        << s.object.error;
  }
  EXPECT_EQ(by_threads[0].extra["stopped_at"], by_threads[1].extra["stopped_at"]);
  EXPECT_EQ(by_threads[0].stats.bimanual_candidates, by_threads[1].stats.bimanual_candidates);
  EXPECT_EQ(by_threads[0].object.error, by_threads[1].object.error);
}

// SIGKILL after the first grasp, then resume: the same rows, counters and decision as without
// the kill.
TEST(PlanBudget, SigkillThenResumeGivesTheSameExhaustedDecision) {
  const PatienceCase c = ChoosePatience(LongerCylinder());
  ASSERT_GE(c.stop_attempt, 0);
  const std::string ref_path = Dir() + "/cylinder10_ref.db";
  EXPECT_EQ(ExitCode(RunBigrasp(WithPatience(PlanArgs(LongerCylinder(), ref_path), c.patience))), 4);
  const Stored want = Read(ref_path, "cylinder10");
  ASSERT_EQ(want.grasps.size(), c.rows.size());
  const std::string db = Dir() + "/cylinder10_killed.db";
  const int ks = RunBigrasp(With(WithPatience(PlanArgs(LongerCylinder(), db), c.patience), {"--debug-kill-after", "1"}));
  ASSERT_TRUE(WIFSIGNALED(ks) && WTERMSIG(ks) == SIGKILL);
  EXPECT_EQ(ExitCode(RunBigrasp(WithPatience(PlanArgs(LongerCylinder(), db), c.patience))), 4);
  const Stored got = Read(db, "cylinder10");
  EXPECT_EQ(got.object.status, db::ObjectStatus::kExhausted);
  ASSERT_EQ(got.grasps.size(), want.grasps.size());
  for (size_t i = 0; i < got.grasps.size(); ++i) EXPECT_TRUE(got.grasps[i] == want.grasps[i]) << "row " << i;
  EXPECT_EQ(got.stats.attempts, want.stats.attempts);
  EXPECT_EQ(got.stats.valid_grasps, want.stats.valid_grasps);
  EXPECT_EQ(got.stats.bimanual_candidates, want.stats.bimanual_candidates);
  EXPECT_EQ(got.extra["stopped_at"], want.extra["stopped_at"]);
  EXPECT_EQ(got.object.error, want.object.error);
}

// A library with a plannable object, a broken mesh, and two objects no grasp exists for: every
// object ends done / failed / exhausted, none 'running'; Ctrl-C in the middle leaves the object
// 'interrupted' and the rest not started; running the same command again finishes it with the
// rows of the uninterrupted run.
TEST(PlanLibrary, NeverLeavesAnObjectRunning) {
  const std::string lib = Dir() + "/library";
  std::filesystem::create_directories(lib);
  std::filesystem::copy_file(kBox, lib + "/box.obj", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(BigSphere(), lib + "/sphere.obj", std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(ShortCylinder(), lib + "/cylinder.obj",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(lib + "/broken.obj") << "this is not a mesh\nf 1 2 3\n";
  auto args = [&](const std::string& db) {
    return std::vector<std::string>{"plan",    "--robot",   kRobot, "--objects",        lib,    "--grasps",
                                    "3",       "--db",      db,     "--threads",        "2",    "--seed",
                                    "4",       "--no-reach", "--medial-samples", "6000", "--quiet"};
  };
  auto statuses = [&](const std::string& db) {
    std::map<std::string, db::ObjectStatus> out;
    db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
    EXPECT_TRUE(gdb.Verify().empty());
    for (const auto& o : gdb.ListObjects()) out[o.name] = o.status;
    return out;
  };
  using S = db::ObjectStatus;
  const std::map<std::string, S> final_statuses{
      {"box", S::kDone}, {"broken", S::kFailed}, {"cylinder", S::kExhausted}, {"sphere", S::kExhausted}};

  const std::string ref = Dir() + "/library_ref.db";
  const TimedRun r = RunBigraspTimed(args(ref));
  EXPECT_EQ(ExitCode(r.status), 0);
  EXPECT_EQ(statuses(ref), final_statuses);
  EXPECT_NE(r.out.find("library " + lib + ": 4 objects: 1 done, 2 exhausted, 1 failed, 0 interrupted, 0 not started\n"),
            std::string::npos)
      << r.out;

  // Ctrl-C during the first object (box, after its first grasp).
  const std::string db = Dir() + "/library_interrupted.db";
  const TimedRun i = RunBigraspTimed(With(args(db), {"--debug-interrupt-after", "1"}));
  EXPECT_EQ(ExitCode(i.status), 130);
  EXPECT_EQ(statuses(db), (std::map<std::string, S>{{"box", S::kInterrupted}}));
  EXPECT_NE(i.out.find(": 4 objects: 0 done, 0 exhausted, 0 failed, 1 interrupted, 3 not started\n"), std::string::npos)
      << i.out;
  const TimedRun again = RunBigraspTimed(args(db));
  EXPECT_EQ(ExitCode(again.status), 0);
  EXPECT_EQ(statuses(db), final_statuses);
  const Stored want = Read(ref, "box"), got = Read(db, "box");
  ASSERT_EQ(got.grasps.size(), 3u);
  ASSERT_EQ(got.grasps.size(), want.grasps.size());
  for (size_t k = 0; k < got.grasps.size(); ++k) EXPECT_TRUE(got.grasps[k] == want.grasps[k]) << "row " << k;
  EXPECT_EQ(got.stats.attempts, want.stats.attempts);
  const Stored broken = Read(db, "broken");
  EXPECT_NE(broken.object.error.find("broken.obj"), std::string::npos) << broken.object.error;
}

TEST(PlanCli, BadBudgetArgumentsGiveOneErrorLine) {
  const std::string err = Dir() + "/bad_budget.err";
  const int st = RunBigrasp(With(PlanArgs(kBox, Dir() + "/bad.db"), {"--max-attempts", "0"}), "", err);
  EXPECT_EQ(ExitCode(st), 1);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "bigrasp: error: plan: --max-attempts must be >= 1 (got 0)\n");
  EXPECT_FALSE(std::filesystem::exists(Dir() + "/bad.db"));
  // A negative count is refused at parse time (it would wrap into a huge unsigned value).
  const std::string err2 = Dir() + "/bad_patience.err";
  const int st2 = RunBigrasp(With(PlanArgs(kBox, Dir() + "/bad.db"), {"--patience", "-5"}), "", err2);
  EXPECT_NE(ExitCode(st2), 0);
  std::ifstream in2(err2);
  const std::string text2((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text2.substr(0, text2.find('\n')), "--patience: expected a whole number >= 0, got '-5'");
  EXPECT_FALSE(std::filesystem::exists(Dir() + "/bad.db"));
}

}  // namespace
}  // namespace bigrasp
