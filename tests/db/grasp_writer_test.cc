#include "db/grasp_writer.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <map>
#include <numeric>
#include <thread>

#include "core/error.h"
#include "db/db_test_util.h"

namespace bigrasp::db {
namespace {

using testing::RandomGrasp;
using testing::ScratchDir;
using testing::Seed;

TEST(GraspWriter, ThreadsPushAllGraspsAndWriterSortsWithinBatch) {
  ScratchDir dir("writer");
  const std::string path = dir.File("w.db");
  testing::SeededDb s;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    s = Seed(db);
  }
  constexpr int kThreads = 4, kPerThread = 250;
  GraspWriter writer(path, GraspWriterOptions{64, 200});
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      Rng rng = Rng::ForStream(1, t);
      for (int i = 0; i < kPerThread; i += 5) {
        std::vector<GraspRecord> chunk;
        for (int k = 0; k < 5; ++k) chunk.push_back(RandomGrasp(rng, s.run_id, s.object_id, t * kPerThread + i + k, 4));
        std::reverse(chunk.begin(), chunk.end());  // descending: the writer must sort them
        writer.Push(std::move(chunk));
      }
    });
  }
  for (auto& th : threads) th.join();
  writer.Flush();
  const GraspWriterStats stats = writer.Close();
  EXPECT_EQ(stats.inserted, kThreads * kPerThread);
  EXPECT_EQ(stats.skipped, 0);
  EXPECT_GE(stats.transactions, 1);
  GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  EXPECT_EQ(db.CountGrasps(), kThreads * kPerThread);
  EXPECT_TRUE(db.Verify().empty());
  // Every pushed grasp is stored once, bit-exactly (the same records regenerated from the threads'
  // streams), and within each pushed chunk (5 attempts pushed in DESCENDING order, one Push) the ids
  // ascend with the attempt: the writer sorts a transaction by (run, object, attempt) and never
  // splits a push.
  std::map<int64_t, GraspRecord> expected;
  for (int t = 0; t < kThreads; ++t) {
    Rng rng = Rng::ForStream(1, t);
    for (int i = 0; i < kPerThread; i += 5)
      for (int k = 0; k < 5; ++k) {
        GraspRecord g = RandomGrasp(rng, s.run_id, s.object_id, t * kPerThread + i + k, 4);
        expected[g.attempt] = AsStored(g);  // as read back: contacts in float32
      }
  }
  std::map<int64_t, int64_t> id_of_attempt;
  for (GraspRecord g : db.ReadGrasps(s.object_id)) {
    id_of_attempt[g.attempt] = g.id;
    ASSERT_TRUE(expected.count(g.attempt)) << g.attempt;
    g.id = 0;
    EXPECT_TRUE(g == expected.at(g.attempt)) << "attempt " << g.attempt;
  }
  ASSERT_EQ(id_of_attempt.size(), expected.size());
  for (int64_t a = 0; a < kThreads * kPerThread; a += 5)
    for (int64_t k = 1; k < 5; ++k) EXPECT_LT(id_of_attempt.at(a + k - 1), id_of_attempt.at(a + k)) << a + k;
}

TEST(GraspWriter, SinglePusherInOrderChunksGivesIdsInAttemptOrder) {
  ScratchDir dir("order");
  const std::string path = dir.File("o.db");
  testing::SeededDb s;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    s = Seed(db);
  }
  Rng rng(2);
  {
    GraspWriter writer(path);
    for (int chunk = 0; chunk < 20; ++chunk) {
      std::vector<GraspRecord> v;
      for (int k = 0; k < 10; ++k) v.push_back(RandomGrasp(rng, s.run_id, s.object_id, chunk * 10 + k, 2));
      std::reverse(v.begin(), v.end());  // results of a parallel chunk arrive in any order
      writer.Push(std::move(v));
      if (chunk % 5 == 0) writer.Flush();  // forces chunk boundaries between transactions
    }
    EXPECT_EQ(writer.Close().out_of_order, 0);
  }
  GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  const auto grasps = db.ReadGrasps(s.object_id);
  ASSERT_EQ(grasps.size(), 200u);
  for (size_t i = 0; i < grasps.size(); ++i) {
    EXPECT_EQ(grasps[i].attempt, static_cast<int64_t>(i));
    if (i > 0) {
      EXPECT_GT(grasps[i].id, grasps[i - 1].id);
    }
  }
}

TEST(GraspWriter, OpRunsAfterEarlierGraspsAndErrorsPropagate) {
  ScratchDir dir("op");
  const std::string path = dir.File("p.db");
  testing::SeededDb s;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    s = Seed(db);
  }
  Rng rng(3);
  GraspWriter writer(path);
  writer.Push(RandomGrasp(rng, s.run_id, s.object_id, 0));
  int64_t seen = -1;
  writer.PushOp([&](GraspDb& db) {
    seen = db.CountGrasps();
    db.SetObjectStatus(s.object_id, ObjectStatus::kDone);
  });
  writer.Flush();
  EXPECT_EQ(seen, 1);
  GraspRecord bad = RandomGrasp(rng, s.run_id, s.object_id, 1);
  bad.contacts.clear();
  writer.Push(bad);
  EXPECT_THROW(writer.Flush(), Error);
  EXPECT_THROW(writer.Push(RandomGrasp(rng, s.run_id, s.object_id, 2)), Error);
  EXPECT_THROW(writer.Close(), Error);
  GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  EXPECT_EQ(db.CountGrasps(), 1);
  EXPECT_EQ(db.ReadObject(s.object_id)->status, ObjectStatus::kDone);
}

TEST(GraspWriter, OpenErrorIsReportedByConstructor) {
  ScratchDir dir("openerr");
  EXPECT_THROW(GraspWriter(dir.File("missing.db")), Error);
}

// ---- crash safety ------------------------------------------------------------------------------

constexpr int kBatch = 50;

// Child: resume from what is stored, then write batches of kBatch attempts forever, reporting each
// committed batch index through the pipe. Uses GraspDb directly or the GraspWriter.
[[noreturn]] void ChildWriteLoop(const std::string& path, int fd, bool use_writer) {
  try {
    GraspDb db = GraspDb::Open(path, OpenMode::kReadWrite);
    const auto objects = db.ListObjects();
    const auto runs = db.ListRuns();
    const int64_t object_id = objects.at(0).id, run_id = runs.at(0).id;
    int64_t next = db.MaxAttempt(run_id, object_id) + 1;
    std::unique_ptr<GraspWriter> writer;
    if (use_writer) writer = std::make_unique<GraspWriter>(path);
    for (int iter = 0; iter < 100000; ++iter) {
      std::vector<GraspRecord> batch;
      for (int k = 0; k < kBatch; ++k) {
        Rng rng = Rng::ForStream(99, static_cast<uint64_t>(next + k));
        batch.push_back(RandomGrasp(rng, run_id, object_id, next + k));
      }
      if (writer) {
        writer->Push(std::move(batch));
        writer->Flush();
      } else {
        db.InsertGrasps(batch);
      }
      const int64_t batch_index = next / kBatch;
      if (::write(fd, &batch_index, sizeof(batch_index)) != sizeof(batch_index)) ::_exit(3);
      next += kBatch;
    }
  } catch (...) {
    ::_exit(2);
  }
  ::_exit(0);
}

// Reads exactly one int64 from fd; false on EOF/error.
bool ReadReport(int fd, int64_t* value) {
  char* p = reinterpret_cast<char*>(value);
  size_t got = 0;
  while (got < sizeof(*value)) {
    const ssize_t n = ::read(fd, p + got, sizeof(*value) - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    got += static_cast<size_t>(n);
  }
  return true;
}

void RunKillTest(bool use_writer) {
  ScratchDir dir(use_writer ? "kill_writer" : "kill_db");
  const std::string path = dir.File("k.db");
  testing::SeededDb s;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    s = Seed(db);
  }  // closed: the child must not inherit an open connection
  int64_t committed_batches = 0;  // batches the children reported (all must survive)
  // Kill after N more reported batches; the kill lands somewhere inside the next batch's write.
  for (int reports_before_kill : {1, 2, 5, 1, 9, 3}) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      ChildWriteLoop(path, fds[1], use_writer);
    }
    ::close(fds[1]);
    int64_t last = -1;
    for (int r = 0; r < reports_before_kill; ++r) {
      ASSERT_TRUE(ReadReport(fds[0], &last)) << "child stopped early";
      ASSERT_EQ(last, committed_batches) << "child resumed at the wrong batch";
      ++committed_batches;
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    // Reports that were in flight when it died are committed too.
    int64_t extra;
    while (ReadReport(fds[0], &extra)) {
      EXPECT_EQ(extra, committed_batches);
      ++committed_batches;
    }
    ::close(fds[0]);

    GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
    const auto problems = db.Verify();
    EXPECT_TRUE(problems.empty()) << problems.front();
    const auto attempts = db.AttemptsDone(s.run_id, s.object_id);
    const int64_t count = db.CountGrasps();
    EXPECT_EQ(static_cast<int64_t>(attempts.size()), count);  // no duplicates
    EXPECT_EQ(count % kBatch, 0) << "a batch was partially committed";
    // Every reported batch is there; at most one unreported batch (committed just before the kill).
    EXPECT_GE(count, committed_batches * kBatch);
    EXPECT_LE(count, (committed_batches + 1) * kBatch);
    // Contiguous attempts 0..count-1.
    EXPECT_EQ(*attempts.begin(), 0);
    EXPECT_EQ(*attempts.rbegin(), count - 1);
    if (count > committed_batches * kBatch) ++committed_batches;  // the next child resumes after it
    // Stored values are the deterministic ones (spot check).
    const auto g = db.ReadGrasps(s.object_id, GraspFilter{std::nullopt, std::nullopt, std::nullopt, 1, std::nullopt});
    Rng rng = Rng::ForStream(99, 0);
    GraspRecord expected = AsStored(RandomGrasp(rng, s.run_id, s.object_id, 0));
    expected.id = g.at(0).id;
    EXPECT_TRUE(g.at(0) == expected);
  }
  EXPECT_GE(committed_batches, 21);
}

TEST(GraspDbCrash, SigkillDuringInsertGraspsLosesNoCommittedBatch) { RunKillTest(false); }
TEST(GraspDbCrash, SigkillDuringGraspWriterLosesNoCommittedBatch) { RunKillTest(true); }

}  // namespace
}  // namespace bigrasp::db
