// `bigrasp plan` when the database's disk fills (issue 15, part 4), simulated by a file size limit
// (RLIMIT_FSIZE, `ulimit -f`) on the child process: the writes then fail with EFBIG, which SQLite
// reports as a disk I/O error (a real full disk gives SQLITE_FULL; checked by hand on a 2 MB tmpfs,
// docs/database.md "Disk full"). For limits that hit at creation, at the first writes and while
// the WAL grows mid-run, the plan must end with ONE error line naming the database file and the
// problem and exit 1 (no signal, no hang: the hang guard of RunBigraspLimited), leave a database
// that passes `PRAGMA integrity_check` and `bigrasp db verify` whose grasps are a prefix of an
// uninterrupted run's, and the same command with space must resume and end with exactly the
// uninterrupted run's rows (every grasp column but the database-local id; grasp rows have no
// wall-clock columns) and the same `db digest` (object rows, integer counters, grasps).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "tools/limited_run.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;
using test::LimitOptions;
using test::RunBigraspLimited;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kObject = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";
constexpr int kGrasps = 60;

std::string ScratchRoot() { return "/tmp/bigrasp_disk_full_" + std::to_string(getpid()); }

// Removes this process's scratch folder after the last test.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(ScratchRoot()); }
};
[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

std::string Scratch(const std::string& name) {
  const std::string dir = ScratchRoot() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> PlanArgs(const std::string& db) {
  return {"plan", "--robot", kRobot, "--object", kObject, "--grasps", std::to_string(kGrasps), "--db", db,
          "--threads", "2", "--seed", "4", "--no-reach", "--medial-samples", "6000", "--quiet",
          // Small transactions whatever the machine's speed: the writer's group commit batches by
          // how fast the planner is, and on an idle fast machine all 60 grasps went into one or
          // two commits, so the 600 KiB limit landed after the last grasp (session 9).
          "--debug-commit-batch", "4"};
}

std::vector<db::GraspRecord> Rows(const std::string& path, const std::string& object = "box") {
  db::GraspDb gdb = db::GraspDb::Open(path, db::OpenMode::kReadOnly);
  const auto obj = gdb.FindObject(object);
  if (!obj) return {};
  std::vector<db::GraspRecord> rows = gdb.ReadGrasps(obj->id);
  for (auto& g : rows) g.id = 0;  // database-local
  return rows;
}

std::string IntegrityCheck(const std::string& path) {
  sqlite3* db = nullptr;
  std::string out;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* s = nullptr;
    if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &s, nullptr) == SQLITE_OK) {
      while (sqlite3_step(s) == SQLITE_ROW) out += reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    } else {
      out = sqlite3_errmsg(db);
    }
    sqlite3_finalize(s);
  } else {
    out = "cannot open";
  }
  sqlite3_close(db);
  return out;
}

std::string Digest(const std::string& path) {
  const test::LimitedRun r = RunBigraspLimited({"db", "digest", path});
  EXPECT_TRUE(r.Exited(0)) << r.Describe();
  return r.out;
}

// The uninterrupted run, once per process.
struct Reference {
  std::string db;
  std::vector<db::GraspRecord> rows;
  std::string digest;
};
const Reference& Ref() {
  static const Reference ref = [] {
    Reference r;
    r.db = Scratch("ref") + "/ref.db";
    const test::LimitedRun run = RunBigraspLimited(PlanArgs(r.db));
    EXPECT_TRUE(run.Exited(0)) << run.Describe();
    r.rows = Rows(r.db);
    r.digest = Digest(r.db);
    return r;
  }();
  return ref;
}

// The one error line of a plan that hit the limit.
void ExpectOneDiskFullLine(const test::LimitedRun& r, const std::string& db) {
  ASSERT_FALSE(r.timed_out) << "hang: " << r.Describe();
  ASSERT_TRUE(WIFEXITED(r.status)) << "killed by a signal: " << r.Describe();
  EXPECT_EQ(WEXITSTATUS(r.status), 1) << r.Describe();
  const std::vector<std::string> lines = r.ErrLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("bigrasp: error: ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("'" + db + "'"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("disk full or file size limit reached"), std::string::npos) << lines[0];
}

// Fails mid-run, checks the database left behind, resumes with space, compares with the reference.
void FailThenResume(long long limit, bool ignore_sigxfsz, const std::string& name) {
  SCOPED_TRACE(name + ": limit " + std::to_string(limit) + " bytes");
  const Reference& ref = Ref();
  ASSERT_EQ(ref.rows.size(), static_cast<size_t>(kGrasps));
  const std::string db = Scratch(name) + "/x.db";
  LimitOptions o;
  o.fsize_limit = limit;
  o.ignore_sigxfsz = ignore_sigxfsz;
  const test::LimitedRun failed = RunBigraspLimited(PlanArgs(db), o);
  ExpectOneDiskFullLine(failed, db);
  std::printf("[%s] limit %lld bytes: %s", name.c_str(), limit, failed.err.c_str());

  EXPECT_EQ(IntegrityCheck(db), "ok");
  const test::LimitedRun verify = RunBigraspLimited({"db", "verify", db});
  EXPECT_TRUE(verify.Exited(0)) << verify.Describe() << verify.out;
  const std::vector<db::GraspRecord> part = Rows(db);
  std::printf("[%s] %zu of %d grasps committed before the limit\n", name.c_str(), part.size(), kGrasps);
  ASSERT_GE(part.size(), 1u) << "the limit hit before any grasp: choose a larger one";
  ASSERT_LT(part.size(), ref.rows.size()) << "the limit never hit: choose a smaller one";
  for (size_t i = 0; i < part.size(); ++i) EXPECT_TRUE(part[i] == ref.rows[i]) << "committed row " << i;
  {
    db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
    const auto obj = gdb.FindObject("box");
    ASSERT_TRUE(obj.has_value());
    EXPECT_EQ(obj->status, db::ObjectStatus::kRunning);  // not 'failed': the object is fine; resumable
  }

  const test::LimitedRun resumed = RunBigraspLimited(PlanArgs(db));
  ASSERT_TRUE(resumed.Exited(0)) << resumed.Describe();
  const std::vector<db::GraspRecord> got = Rows(db);
  ASSERT_EQ(got.size(), ref.rows.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(got[i] == ref.rows[i]) << "row " << i;
  EXPECT_EQ(Digest(db), ref.digest);
  EXPECT_EQ(IntegrityCheck(db), "ok");
}

// Where the limits land follows the page size (schema 4: 16 KiB pages, docs/database.md "Page
// size"; the limits were 100 KiB and 250 KiB with the 4 KiB pages before) and the schema's page
// count: the database file after creation is 320 KiB at schema 5 (20 schema pages: the physics and
// convex_pieces tables and their primary-key indexes added 4 to schema 4's 16; the limits were
// 300 KiB and 600 KiB then), checkpointed when the creating connection closes, and the writer's WAL
// starts empty; each commit of the writer (at most 4 grasps: --debug-commit-batch) appends a few
// 16 KiB pages (grasp rows, indexes, R*Tree), so 350 KiB hits within the first commits, 650 KiB
// later. Both hit the growing WAL, below SQLite's automatic checkpoint (4 MiB, GraspDb::Open).
TEST(PlanDiskFull, LimitAtTheFirstGraspsThenResume) { FailThenResume(350 * 1024, true, "first_grasps"); }
TEST(PlanDiskFull, LimitWhileTheWalGrowsThenResume) { FailThenResume(650 * 1024, true, "wal_grows"); }
// Without SIGXFSZ ignored by the parent: bigrasp ignores it itself, so `ulimit -f` gives the error
// line instead of "File size limit exceeded (core dumped)".
TEST(PlanDiskFull, BigraspIgnoresSigxfszItself) { FailThenResume(650 * 1024, false, "sigxfsz_default"); }

// Limits below what creating the schema writes (0: nothing; 16 KiB: below the 32 KiB -shm; 64 KiB:
// the schema's WAL frames, 320 KiB of 16 KiB pages): one line, exit 1, no half-created file left, and a rerun with space
// creates it and gives the reference rows.
TEST(PlanDiskFull, LimitAtCreation) {
  const Reference& ref = Ref();
  for (const long long limit : {0LL, 16LL * 1024, 64LL * 1024}) {
    SCOPED_TRACE("limit " + std::to_string(limit));
    const std::string db = Scratch("create_" + std::to_string(limit)) + "/x.db";
    LimitOptions o;
    o.fsize_limit = limit;
    const test::LimitedRun failed = RunBigraspLimited(PlanArgs(db), o);
    ExpectOneDiskFullLine(failed, db);
    std::printf("[create] limit %lld bytes: %s", limit, failed.err.c_str());
    for (const char* ext : {"", "-wal", "-shm"}) EXPECT_FALSE(fs::exists(db + ext)) << db + ext << " left behind";
    const test::LimitedRun again = RunBigraspLimited(PlanArgs(db));
    ASSERT_TRUE(again.Exited(0)) << again.Describe();
    EXPECT_EQ(Digest(db), ref.digest);
  }
}

// A library stops at the first storage error instead of recording that object and every later one
// 'failed' (each costing its object setup); the rerun completes both objects.
TEST(PlanDiskFull, LibraryStopsAtOnceAndResumes) {
  const std::string dir = Scratch("library");
  const std::string manifest = dir + "/lib.json";
  std::ofstream(manifest) << "[{\"path\": \"" << kObject << "\", \"name\": \"a\"}, {\"path\": \"" << kObject
                          << "\", \"name\": \"b\"}]";
  auto args = [&](const std::string& db) {
    return std::vector<std::string>{"plan", "--robot", kRobot, "--objects", manifest, "--grasps", "20", "--db", db,
                                    "--threads", "2", "--seed", "4", "--no-reach", "--medial-samples", "6000",
                                    "--quiet"};
  };
  const std::string ref = dir + "/ref.db", db = dir + "/x.db";
  const test::LimitedRun r = RunBigraspLimited(args(ref));
  ASSERT_TRUE(r.Exited(0)) << r.Describe();
  LimitOptions o;
  // About object a's 20 grasps: where the limit lands (in a's grasps, at b's registration, in b's
  // first grasps) depends on how the writer batched its transactions, which follows the clock.
  // (150 KiB with the 4 KiB pages before schema 4; see LimitAtTheFirstGraspsThenResume.)
  o.fsize_limit = 400 * 1024;
  const test::LimitedRun failed = RunBigraspLimited(args(db), o);
  ExpectOneDiskFullLine(failed, db);
  // The summary line is "library <path>: N objects: ..." (the scratch path itself holds "library").
  EXPECT_TRUE(failed.out.rfind("library ", 0) != 0 && failed.out.find("\nlibrary ") == std::string::npos)
      << "the library summary is not printed: " << failed.out;
  {
    db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
    const auto objects = gdb.ListObjects();
    // The object the limit hit stays 'running' (resumable), one before it is 'done', none is
    // 'failed', and nothing after it was started.
    int running = 0;
    for (const auto& o2 : objects) {
      EXPECT_NE(o2.status, db::ObjectStatus::kFailed) << o2.name;
      if (o2.status == db::ObjectStatus::kRunning) ++running;
    }
    EXPECT_LE(running, 1);
    if (const auto a = gdb.FindObject("a"); a && a->status == db::ObjectStatus::kRunning) {
      EXPECT_FALSE(gdb.FindObject("b").has_value()) << "object b was started after the storage error on a";
    }
  }
  EXPECT_EQ(IntegrityCheck(db), "ok");
  const test::LimitedRun again = RunBigraspLimited(args(db));
  ASSERT_TRUE(again.Exited(0)) << again.Describe();
  EXPECT_EQ(Digest(db), Digest(ref));
  EXPECT_EQ(Rows(db, "b"), Rows(ref, "b"));
}

}  // namespace
}  // namespace bigrasp
