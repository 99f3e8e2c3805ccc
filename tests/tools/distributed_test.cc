// Library runs across processes as users run them (issue 12): `mpirun -n 3 --oversubscribe plan
// --mpi`, shards 1/3..3/3 joined with `db merge`, a worker rank SIGKILLed (the job aborts; a rerun
// completes; with --enable-recovery its object is re-queued and the job completes), and merges of
// other robots or parameters refused. "Same rows" = the same `db digest` (every grasp field and the
// integer counters, no row ids, no times).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tools/run_bigrasp.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;
using test::BigraspBinary;
using test::RunBigrasp;
using test::Slurp;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kObjects = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/";

struct Dir {
  fs::path path;
  explicit Dir(const std::string& name)
      : path(fs::temp_directory_path() / ("bigrasp_distributed_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
};

// A small library: two bundled objects and a scaled copy (names are the keys, so seeds differ).
std::string WriteLibrary(const Dir& d) {
  const nlohmann::json lib = nlohmann::json::array({
      {{"path", kObjects + "box.obj"}, {"name", "box"}},
      {{"path", kObjects + "bowl.obj"}, {"name", "bowl"}},
      {{"path", kObjects + "box.obj"}, {"name", "box_small"}, {"scale", 0.8}},
  });
  const std::string path = d / "lib.json";
  std::ofstream(path) << lib.dump(1);
  return path;
}

std::vector<std::string> PlanArgs(const std::string& lib, const std::string& db) {
  return {"plan", "--robot", kRobot, "--objects", lib, "--db", db, "--grasps", "3", "--seed", "5",
          "--no-reach", "--medial-samples", "6000", "--quiet"};
}

// Runs a program found on PATH; returns the raw wait status. stdout/stderr to files.
int RunProgram(const std::vector<std::string>& args, const std::string& out_path, const std::string& err_path) {
  const pid_t pid = fork();
  if (pid == 0) {
    for (const auto& [path, fd] : {std::pair<const std::string&, int>{out_path, 1}, {err_path, 2}}) {
      const int f = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (f < 0) _exit(126);
      dup2(f, fd);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

std::vector<std::string> Mpirun(int ranks, std::vector<std::string> extra_mpirun, const std::vector<std::string>& bigrasp_args) {
  std::vector<std::string> a = {"timeout", "300", "mpirun", "-n", std::to_string(ranks), "--oversubscribe"};
  // Under ASan (scripts/sanitize.sh exports BIGRASP_SANITIZER): the ranks record whole malloc stacks,
  // so that LeakSanitizer sees the Open MPI frames of what MPI_Init_thread never frees (the fast
  // unwinder stops in libc's frames) and tests/sanitizers/lsan.supp can name them; ~5 % slower.
  const char* sanitizer = std::getenv("BIGRASP_SANITIZER");
  if (sanitizer != nullptr && std::string(sanitizer) == "address") {
    const char* asan = std::getenv("ASAN_OPTIONS");
    a.push_back("-x");
    a.push_back(std::string("ASAN_OPTIONS=") + (asan != nullptr ? std::string(asan) + ":" : "") +
                "fast_unwind_on_malloc=0");
  }
  a.insert(a.end(), extra_mpirun.begin(), extra_mpirun.end());
  a.push_back(BigraspBinary());
  a.insert(a.end(), bigrasp_args.begin(), bigrasp_args.end());
  return a;
}

// mpirun --enable-recovery exits 0 whatever its ranks exit with (Open MPI 4.1): the ranks run under
// a wrapper that writes each one's exit status to <dir>/rank<R>.rc.
std::vector<std::string> RecordingRankStatus(std::vector<std::string> cmd, const Dir& d) {
  const std::string wrapper = d / "rank.sh";
  {
    std::ofstream w(wrapper);
    w << "#!/bin/sh\n\"$@\"\nrc=$?\necho \"$rc\" > \"" << (d / "rank") << "$OMPI_COMM_WORLD_RANK.rc\"\nexit $rc\n";
  }
  fs::permissions(wrapper, fs::perms::owner_all);
  cmd.insert(std::find(cmd.begin(), cmd.end(), BigraspBinary()), wrapper);
  return cmd;
}

std::string Digest(const std::string& db, const Dir& d) {
  const std::string out = d / "digest.out", err = d / "digest.err";
  const int st = RunBigrasp({"db", "digest", db}, out, err);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << Slurp(err);
  return Slurp(out);
}

int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

// The single-process run every other run is compared with; planned once per test process (ctest
// runs each test in its own process, so the folder carries the pid).
struct Baseline {
  Dir dir{"base"};
  std::string lib, db, digest, error;
  Baseline() {
    // CI runs as root: Open MPI refuses that unless told.
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    lib = WriteLibrary(dir);
    db = dir / "single.db";
    const int st = RunBigrasp(PlanArgs(lib, db), dir / "single.out", dir / "single.err");
    if (ExitCode(st) != 0) {
      error = "single-process plan failed: " + Slurp(dir / "single.err");
      return;
    }
    digest = Digest(db, dir);
    if (digest.find("total 3 9 ") == std::string::npos) error = "unexpected single-process digest:\n" + digest;
  }
};

class Distributed : public ::testing::Test {
 protected:
  void SetUp() override {
    static Baseline base;
    ASSERT_TRUE(base.error.empty()) << base.error;
    lib_ = base.lib;
    single_db_ = base.db;
    single_ = base.digest;
  }
  std::string lib_, single_db_, single_;
};

#ifdef BIGRASP_TEST_MPI
TEST_F(Distributed, MpiRanksGiveTheRowsOfOneProcess) {
  const Dir d("mpi");
  std::vector<std::string> args = PlanArgs(lib_, d / "mpi.db");
  args.insert(args.end(), {"--mpi", "--threads", "1"});
  const int st = RunProgram(Mpirun(3, {}, args), d / "out", d / "err");
  ASSERT_EQ(ExitCode(st), 0) << "is mpirun installed (scripts/setup.sh)?\n" << Slurp(d / "err") << Slurp(d / "out");
  const std::string out = Slurp(d / "out");
  EXPECT_NE(out.find("library (mpi, 3 ranks): 3 objects: 3 done"), std::string::npos) << out;
  EXPECT_EQ(Digest(d / "mpi.db", d), single_);
}

TEST_F(Distributed, KilledWorkerAbortsTheJobAndARerunCompletes) {
  const Dir d("kill");
  std::vector<std::string> args = PlanArgs(lib_, d / "k.db");
  args.insert(args.end(), {"--mpi", "--threads", "1", "--debug-kill-after", "1", "--debug-hooks-rank", "1"});
  const int st = RunProgram(Mpirun(3, {}, args), d / "out1", d / "err1");
  EXPECT_NE(ExitCode(st), 0) << "mpirun reports the killed rank\n" << Slurp(d / "out1");
  EXPECT_NE(Digest(d / "k.db", d), single_) << "the killed job did not finish the library";
  std::vector<std::string> again = PlanArgs(lib_, d / "k.db");
  again.insert(again.end(), {"--mpi", "--threads", "1"});
  const int st2 = RunProgram(Mpirun(3, {}, again), d / "out2", d / "err2");
  ASSERT_EQ(ExitCode(st2), 0) << Slurp(d / "err2");
  EXPECT_EQ(Digest(d / "k.db", d), single_);
}

TEST_F(Distributed, KilledWorkersObjectIsRequeuedWithRecovery) {
  const Dir d("requeue");
  std::vector<std::string> args = PlanArgs(lib_, d / "r.db");
  args.insert(args.end(), {"--mpi", "--threads", "1", "--mpi-timeout", "3", "--debug-kill-after", "1",
                           "--debug-hooks-rank", "1"});
  args.erase(std::find(args.begin(), args.end(), "--quiet"));  // the re-queue is logged
  RunProgram(RecordingRankStatus(Mpirun(3, {"--enable-recovery"}, args), d), d / "out", d / "err");
  EXPECT_EQ(Slurp(d / "rank0.rc"), "0\n") << Slurp(d / "err");  // every object done after the re-queue
  EXPECT_NE(Slurp(d / "err").find("re-queued"), std::string::npos) << Slurp(d / "err");
  EXPECT_NE(Slurp(d / "out").find("3 done"), std::string::npos) << Slurp(d / "out");
  EXPECT_EQ(Digest(d / "r.db", d), single_);
}

// The exit status says what happened (issue 26: rank 0 exited 0 whenever a worker had died). With
// one worker, killed on its first object, that object is re-queued but no worker is left: the
// library is incomplete, and rank 0 exits 130 (docs/distributed.md), naming the objects not
// started; a rerun completes it. mpirun --enable-recovery itself reports 0 whatever its ranks exit
// with (Open MPI 4.1, checked by hand), so each rank runs under a wrapper that records its status.
TEST_F(Distributed, LibraryLeftIncompleteByADeadWorkerExits130) {
  const Dir d("lastworker");
  std::vector<std::string> args = PlanArgs(lib_, d / "l.db");
  args.insert(args.end(), {"--mpi", "--threads", "1", "--mpi-timeout", "3", "--debug-kill-after", "1",
                           "--debug-hooks-rank", "1"});
  RunProgram(RecordingRankStatus(Mpirun(2, {"--enable-recovery"}, args), d), d / "out", d / "err");
  EXPECT_EQ(Slurp(d / "rank0.rc"), "130\n") << Slurp(d / "err") << Slurp(d / "out");
  EXPECT_NE(Slurp(d / "out").find("not started"), std::string::npos) << Slurp(d / "out");
  EXPECT_NE(Digest(d / "l.db", d), single_);
  std::vector<std::string> again = PlanArgs(lib_, d / "l.db");
  again.insert(again.end(), {"--mpi", "--threads", "1"});
  ASSERT_EQ(ExitCode(RunProgram(Mpirun(2, {}, again), d / "out2", d / "err2")), 0) << Slurp(d / "err2");
  EXPECT_EQ(Digest(d / "l.db", d), single_);
}

// A bug on a rank (an InternalError, not a bigrasp::Error) ends the job through MPI_Abort with its
// message (issue 26: only bigrasp::Error was caught, so std::terminate ended the rank with
// "terminate called after throwing ..." and no bigrasp line).
TEST_F(Distributed, InternalErrorOnAWorkerAbortsTheJobWithItsMessage) {
  const Dir d("internal");
  std::vector<std::string> args = PlanArgs(lib_, d / "i.db");
  args.insert(args.end(), {"--mpi", "--threads", "1", "--debug-internal-error-after", "1", "--debug-hooks-rank", "1"});
  const int st = RunProgram(Mpirun(3, {}, args), d / "out", d / "err");
  const std::string err = Slurp(d / "err");
  // mpirun exits with MPI_Abort's error code 1 (a rank killed by std::terminate's SIGABRT makes it
  // exit otherwise). Open MPI's own "MPI_ABORT was invoked" banner is not asserted: it travels from
  // the aborting rank to mpirun and is lost when the kill of the job outruns it (seen under load).
  EXPECT_EQ(ExitCode(st), 1) << err;
  EXPECT_NE(err.find("bigrasp: rank 1: internal error: --debug-internal-error-after 1"), std::string::npos) << err;
  EXPECT_EQ(err.find("signal 6"), std::string::npos) << err;
  EXPECT_EQ(err.find("terminate called"), std::string::npos) << err;
  EXPECT_NE(Digest(d / "i.db", d), single_) << "the aborted job did not finish the library";
}

TEST_F(Distributed, MpiNeedsTwoRanks) {
  const Dir d("one");
  std::vector<std::string> args = PlanArgs(lib_, d / "o.db");
  args.push_back("--mpi");
  const int st = RunProgram(Mpirun(1, {}, args), d / "out", d / "err");
  EXPECT_NE(ExitCode(st), 0);
  EXPECT_NE(Slurp(d / "err").find("needs at least 2 ranks"), std::string::npos) << Slurp(d / "err");
}
#else
TEST_F(Distributed, WithoutMpiTheFlagSaysSo) {
  const Dir d("nompi");
  std::vector<std::string> args = PlanArgs(lib_, d / "o.db");
  args.push_back("--mpi");
  const int st = RunBigrasp(args, d / "out", d / "err");
  EXPECT_EQ(ExitCode(st), 1);
  EXPECT_NE(Slurp(d / "err").find("built without MPI"), std::string::npos) << Slurp(d / "err");
}
#endif

TEST_F(Distributed, ShardsMergedGiveTheRowsOfOneProcess) {
  const Dir d("shards");
  std::vector<std::string> inputs;
  int objects = 0;
  for (int k = 1; k <= 3; ++k) {
    const std::string db = d / ("s" + std::to_string(k) + ".db");
    std::vector<std::string> args = PlanArgs(lib_, db);
    args.insert(args.end(), {"--shard", std::to_string(k) + "/3"});
    const int st = RunBigrasp(args, d / "out", d / "err");
    ASSERT_EQ(ExitCode(st), 0) << Slurp(d / "err");
    const std::string out = Slurp(d / "out");
    const size_t at = out.find(" objects: ");
    ASSERT_NE(at, std::string::npos) << out;
    objects += std::stoi(out.substr(out.rfind(':', at) + 1));
    inputs.push_back(db);
  }
  EXPECT_EQ(objects, 3) << "every object in exactly one shard";
  std::vector<std::string> merge = {"db", "merge", d / "merged.db"};
  merge.insert(merge.end(), inputs.begin(), inputs.end());
  const int st = RunBigrasp(merge, d / "out", d / "err");
  ASSERT_EQ(ExitCode(st), 0) << Slurp(d / "err");
  EXPECT_EQ(Digest(d / "merged.db", d), single_);
  // Merging a shard again changes nothing.
  const int again = RunBigrasp({"db", "merge", d / "merged.db", inputs[0]}, d / "out", d / "err");
  EXPECT_EQ(ExitCode(again), 0) << Slurp(d / "err");
  EXPECT_EQ(Digest(d / "merged.db", d), single_);
}

TEST_F(Distributed, MergeRefusesOtherParametersAndOtherRobots) {
  const Dir d("refuse");
  // Shard 1 with another friction coefficient.
  std::vector<std::string> args = PlanArgs(lib_, d / "mu.db");
  args.insert(args.end(), {"--shard", "1/3", "--mu", "0.4"});
  ASSERT_EQ(ExitCode(RunBigrasp(args, d / "out", d / "err")), 0) << Slurp(d / "err");
  int st = RunBigrasp({"db", "merge", d / "m.db", single_db_, d / "mu.db"}, d / "out", d / "err");
  EXPECT_EQ(ExitCode(st), 1);
  const std::string err = Slurp(d / "err");
  // The first differing key names mu (params.palm_candidates.mu sorts before params.wrench.mu: the
  // palm candidates' opposing-wall cone is the run's friction cone).
  EXPECT_NE(err.find("run parameters differ: params."), std::string::npos) << err;
  EXPECT_NE(err.find(".mu is 0.5 in '" + single_db_ + "' but 0.4 in '" + (d / "mu.db") + "'"), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(d / "m.db")) << "a refused merge writes nothing";
  // The same robot under another profile file (other bytes: another robot identity).
  nlohmann::json profile = nlohmann::json::parse(Slurp(kRobot));
  profile["urdf"] = (fs::path(kRobot).parent_path() / profile["urdf"].get<std::string>()).string();
  if (profile.contains("srdf"))
    profile["srdf"] = (fs::path(kRobot).parent_path() / profile["srdf"].get<std::string>()).string();
  std::ofstream(d / "robot.json") << profile.dump(2);
  args = PlanArgs(lib_, d / "robot.db");
  args[2] = d / "robot.json";
  args.insert(args.end(), {"--shard", "2/3"});
  ASSERT_EQ(ExitCode(RunBigrasp(args, d / "out", d / "err")), 0) << Slurp(d / "err");
  st = RunBigrasp({"db", "merge", d / "m.db", single_db_, d / "robot.db"}, d / "out", d / "err");
  EXPECT_EQ(ExitCode(st), 1);
  EXPECT_NE(Slurp(d / "err").find("robots differ: robot.profile_sha256"), std::string::npos) << Slurp(d / "err");
  EXPECT_FALSE(fs::exists(d / "m.db"));
}

TEST_F(Distributed, BadShardArgumentsGiveOneErrorLine) {
  const Dir d("badshard");
  for (const std::string bad : {"0/2", "3/2", "x"}) {
    std::vector<std::string> args = PlanArgs(lib_, d / "b.db");
    args.insert(args.end(), {"--shard", bad});
    EXPECT_EQ(ExitCode(RunBigrasp(args, d / "out", d / "err")), 1) << bad;
    EXPECT_NE(Slurp(d / "err").find("--shard '" + bad + "'"), std::string::npos) << Slurp(d / "err");
  }
  const int st = RunBigrasp({"plan", "--robot", kRobot, "--object", kObjects + "box.obj", "--db", d / "b.db",
                             "--shard", "1/2"}, d / "out", d / "err");
  EXPECT_EQ(ExitCode(st), 1);
  EXPECT_NE(Slurp(d / "err").find("--shard K/N needs a library"), std::string::npos) << Slurp(d / "err");
}

}  // namespace
}  // namespace bigrasp
