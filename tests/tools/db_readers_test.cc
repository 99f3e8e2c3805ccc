// Readers during writes (issue 15, part 5): `db info`, `db report`, `query` and `render` run in
// a loop, as separate processes, on a database while `bigrasp plan` writes it (WAL). Every reader
// must exit 0 and give a consistent answer: db info's and db report's grasp count is a snapshot
// (never decreases between successive readers, equals the sum of the per-object counts printed,
// never exceeds the final count), a query names only grasps of the final database with the same
// attempt and epsilon, render writes its PNG; no reader surfaces SQLITE_BUSY / "locked". The
// writer's rows equal those of the same run without readers. Timings (the writer's wall time with
// and without readers, its longest commit, the -wal size) are printed, never asserted: the machine
// may be loaded. Bounded: the writer plans 120 grasps (~6 s alone on 2 cores), every child has a
// hang guard.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "db/grasp_db.h"
#include "tools/limited_run.h"

namespace bigrasp {
namespace {

namespace fs = std::filesystem;
using test::LimitedRun;
using test::LimitOptions;
using test::RunBigraspLimited;

const std::string kRobot = std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
const std::string kObject = std::string(BIGRASP_SOURCE_DIR) + "/data/objects/box.obj";

std::vector<std::string> PlanArgs(const std::string& db) {
  // Not --quiet: the last stderr lines carry the writer's commit figures ("database writer: ...").
  return {"plan", "--robot", kRobot, "--object", kObject, "--grasps", "120", "--db", db, "--threads", "1",
          "--seed", "5", "--no-reach", "--medial-samples", "6000"};
}

int64_t FileSize(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<int64_t>(st.st_size) : 0;
}

std::string WriterLine(const LimitedRun& r) {
  for (const std::string& l : r.ErrLines())
    if (l.rfind("database writer:", 0) == 0) return l;
  return "(no writer line)";
}

// Runs the writer; while it runs, `during` is called in a loop from another thread; the -wal size
// is sampled every 20 ms. Returns the writer's run.
struct WriterRun {
  LimitedRun run;
  int64_t max_wal = 0;
};
WriterRun RunWriter(const std::string& db, const std::function<void(const std::atomic<bool>&)>& during) {
  WriterRun w;
  std::atomic<bool> done{false};
  std::thread sampler([&] {
    while (!done) {
      w.max_wal = std::max(w.max_wal, FileSize(db + "-wal"));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  std::thread readers;
  if (during) readers = std::thread([&] { during(done); });
  LimitOptions o;
  o.timeout_s = 120;
  w.run = RunBigraspLimited(PlanArgs(db), o);
  done = true;
  sampler.join();
  if (readers.joinable()) readers.join();
  return w;
}

int64_t GraspsInDb(const std::string& db) {
  if (!fs::exists(db)) return 0;
  try {
    db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
    return gdb.CountGrasps();
  } catch (const Error&) {
    return 0;  // being created
  }
}

TEST(DbReaders, ReadersDuringAPlanNeverFailAndSeeSnapshots) {
  const std::string dir = "/tmp/bigrasp_db_readers_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string base_map = dir + "/base.reach";
  {
    const LimitedRun r = RunBigraspLimited({"reach", "build", "--robot", kRobot, "--chain", "base", "--samples",
                                            "20000", "--cell-size", "0.1", "--orientation-divisions", "4",
                                            "--threads", "1", "--seed", "1", "-o", base_map, "--quiet"});
    ASSERT_TRUE(r.Exited(0)) << r.Describe();
  }

  // Alone.
  const std::string alone_db = dir + "/alone.db";
  const WriterRun alone = RunWriter(alone_db, nullptr);
  ASSERT_TRUE(alone.run.Exited(0)) << alone.run.Describe();

  // With readers.
  const std::string db = dir + "/x.db";
  struct Seen {
    int64_t grasps;
    std::string who;
  };
  std::vector<Seen> counts;                      // db info / db report grasp totals, in order
  std::vector<nlohmann::json> hits;              // every query hit
  std::map<std::string, int> runs, failures;     // per reader command
  std::vector<std::string> failure_text;
  double longest_snapshot_hold_s = 0;
  int64_t wal_during_hold = 0, wal_before_hold = 0;
  auto readers = [&](const std::atomic<bool>& writer_done) {
    while (!writer_done && GraspsInDb(db) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const std::regex info_total(R"(counts: \d+ robots, \d+ objects, \d+ runs, (\d+) grasps)");
    const std::regex info_object(R"(object \d+: \S+ \[\w+\] (\d+) grasps)");
    const std::regex report_total(R"(\), (\d+) grasps in \d+ attempts)");
    const std::regex report_hist(R"(epsilon of all (\d+) grasps)");
    LimitOptions o;
    o.timeout_s = 60;
    for (int round = 0; !writer_done; ++round) {
      auto record = [&](const std::string& who, const LimitedRun& r) {
        ++runs[who];
        const bool busy = r.err.find("locked") != std::string::npos || r.err.find("busy") != std::string::npos;
        if (!r.Exited(0) || busy) {
          ++failures[who];
          failure_text.push_back(who + ": " + r.Describe());
          return false;
        }
        return true;
      };
      {
        const LimitedRun r = RunBigraspLimited({"db", "info", db}, o);
        if (record("db info", r)) {
          std::smatch m;
          int64_t total = -1, sum = 0;
          if (std::regex_search(r.out, m, info_total)) total = std::stoll(m[1]);
          for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), info_object); it != std::sregex_iterator();
               ++it)
            sum += std::stoll((*it)[1]);
          EXPECT_EQ(total, sum) << "db info's total is not the sum of its objects:\n" << r.out;
          counts.push_back({total, "db info"});
        }
      }
      {
        const LimitedRun r = RunBigraspLimited({"db", "report", db}, o);
        if (record("db report", r)) {
          std::smatch m, h;
          ASSERT_TRUE(std::regex_search(r.out, m, report_total)) << r.out;
          const int64_t total = std::stoll(m[1]);
          if (std::regex_search(r.out, h, report_hist)) {
            EXPECT_EQ(std::stoll(h[1]), total) << "the histogram counts other grasps than the table:\n" << r.out;
          }
          counts.push_back({total, "db report"});
        }
      }
      {
        const LimitedRun r = RunBigraspLimited({"query", db, "--object", "box", "--object-pose", "0.4 0 1.1 0 0 0",
                                                "--base-map", base_map, "--robot", kRobot, "--format", "json",
                                                "--top", "0", "--min-count", "0", "--free-xy"},
                                               o);
        if (record("query", r)) {
          const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
          ASSERT_TRUE(j.is_object()) << r.out;
          EXPECT_LE(j["stats"]["candidates"].get<int64_t>(), j["stats"]["object_grasps"].get<int64_t>());
          for (const auto& h : j["hits"]) hits.push_back(h);
        }
      }
      if (round % 2 == 0) {
        const std::string png = dir + "/render.png";
        fs::remove(png);
        const LimitedRun r = RunBigraspLimited({"render", "--db", db, "--robot", kRobot, "--png", png}, o);
        if (record("render", r)) {
          EXPECT_TRUE(fs::exists(png));
        }
      }
      if (round == 1) {
        // A long reader: one snapshot held for 2 s while the writer appends (what the -wal does).
        db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
        const auto t0 = std::chrono::steady_clock::now();
        wal_before_hold = FileSize(db + "-wal");
        gdb.ReadSnapshot([&] {
          const int64_t first = gdb.CountGrasps();
          std::this_thread::sleep_for(std::chrono::seconds(2));
          EXPECT_EQ(gdb.CountGrasps(), first) << "a snapshot changed under the reader";
          wal_during_hold = FileSize(db + "-wal");
        });
        longest_snapshot_hold_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    }
  };
  const WriterRun with = RunWriter(db, readers);
  ASSERT_TRUE(with.run.Exited(0)) << with.run.Describe();

  for (const std::string& f : failure_text) ADD_FAILURE() << "reader failed: " << f;
  int total_runs = 0;
  for (const auto& [who, n] : runs) total_runs += n;
  EXPECT_GE(total_runs, 1) << "no reader ran while the writer wrote";

  const int64_t final_count = GraspsInDb(db);
  for (size_t i = 0; i < counts.size(); ++i) {
    EXPECT_LE(counts[i].grasps, final_count) << counts[i].who;
    if (i > 0) {
      EXPECT_GE(counts[i].grasps, counts[i - 1].grasps) << counts[i].who << " after " << counts[i - 1].who;
    }
  }
  {
    db::GraspDb gdb = db::GraspDb::Open(db, db::OpenMode::kReadOnly);
    EXPECT_TRUE(gdb.Verify().empty());
    for (const auto& h : hits) {
      const auto g = gdb.ReadGrasp(h["grasp_id"].get<int64_t>());
      ASSERT_TRUE(g.has_value()) << "query named grasp " << h["grasp_id"] << " which is not in the database";
      EXPECT_EQ(g->attempt, h["attempt"].get<int64_t>());
      EXPECT_EQ(g->epsilon, h["epsilon"].get<double>());
    }
    // Readers do not change what is written.
    db::GraspDb ref = db::GraspDb::Open(alone_db, db::OpenMode::kReadOnly);
    std::vector<db::GraspRecord> a = ref.ReadGrasps(ref.FindObject("box")->id),
                                 b = gdb.ReadGrasps(gdb.FindObject("box")->id);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(a[i] == b[i]) << "row " << i;
  }

  std::printf("writer alone: %.2f s wall, max -wal %lld bytes; %s\n", alone.run.seconds,
              static_cast<long long>(alone.max_wal), WriterLine(alone.run).c_str());
  std::printf("writer with readers: %.2f s wall, max -wal %lld bytes; %s\n", with.run.seconds,
              static_cast<long long>(with.max_wal), WriterLine(with.run).c_str());
  std::printf("readers: ");
  for (const auto& [who, n] : runs) std::printf("%s %d (%d failed); ", who.c_str(), n, failures[who]);
  std::printf("\n%zu query hits checked; grasp totals seen:", hits.size());
  for (const Seen& s : counts) std::printf(" %lld", static_cast<long long>(s.grasps));
  std::printf(" (final %lld)\n", static_cast<long long>(final_count));
  std::printf("long reader: snapshot held %.2f s; -wal %lld bytes before, %lld bytes at its end\n",
              longest_snapshot_hold_s, static_cast<long long>(wal_before_hold),
              static_cast<long long>(wal_during_hold));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bigrasp
