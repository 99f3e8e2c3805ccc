// Grasp database write throughput: grasps/s (12 contacts, 20 joints each) for InsertGrasps batches
// of 1 to 1000 and through the GraspWriter, the file size per grasp and where it goes (dbstat), and
// what the R*Tree trigger and the epsilon index cost per insert. Results: docs/bench/db.md.
// Run: build/bench/bench_db [--benchmark_filter=...]  (writes scratch files under /tmp by default;
// set BIGRASP_BENCH_DIR to put them elsewhere, e.g. on the disk that will hold real databases).
#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/rng.h"
#include "db/grasp_db.h"
#include "db/grasp_writer.h"

namespace bigrasp::db {
namespace {

std::string ScratchPath(const std::string& name) {
  const char* dir = std::getenv("BIGRASP_BENCH_DIR");
  const std::string base = dir ? dir : "/tmp";
  const std::string path = base + "/bigrasp_bench_db_" + std::to_string(::getpid()) + "_" + name + ".db";
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path + ext);
  return path;
}

void RemoveDb(const std::string& path) {
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(path + ext);
}

// CPU seconds of the whole process (all threads): with the machine shared, wall time mostly
// measures waiting for a core, so the benchmark also reports grasps per process-CPU-second.
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Ids {
  int64_t run = 0, object = 0;
};

Ids SeedDb(GraspDb& db) {
  RobotRecord r;
  r.name = "pr2";
  r.profile_sha256 = std::string(64, 'a');
  r.urdf_sha256 = std::string(64, 'b');
  const int64_t robot = db.UpsertRobot(r);
  ObjectRecord o;
  o.name = "vase";
  o.mesh_sha256 = std::string(64, 'c');
  Ids ids;
  ids.object = db.UpsertObject(o);
  RunRecord run;
  run.robot_id = robot;
  ids.run = db.BeginRun(run);
  return ids;
}

PoseRecord RandomPose(Rng& rng) {
  const Quat q = rng.UniformRotation();
  PoseRecord p{rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1), q.w(), q.x(), q.y(), q.z()};
  if (p.qw < 0) p = PoseRecord{p.x, p.y, p.z, -p.qw, -p.qx, -p.qy, -p.qz};
  return p;
}

// A realistic grasp: 3 poses, 20 joints (2 x 7 arm + 2 x 3 finger), 12 contacts.
GraspRecord MakeGrasp(Rng& rng, const Ids& ids, int64_t attempt) {
  GraspRecord g;
  g.run_id = ids.run;
  g.object_id = ids.object;
  g.attempt = attempt;
  g.X_OL = RandomPose(rng);
  g.X_OR = RandomPose(rng);
  g.X_OC = RandomPose(rng);
  for (const char* arm : {"l_", "r_"}) {
    for (int j = 0; j < 7; ++j) g.joints[std::string(arm) + "arm_joint_" + std::to_string(j)] = rng.Uniform(-3, 3);
    for (int j = 0; j < 3; ++j) g.joints[std::string(arm) + "gripper_joint_" + std::to_string(j)] = rng.Uniform(0, 0.04);
  }
  g.epsilon = rng.Uniform(0, 0.3);
  g.gws_volume = rng.Uniform(0, 1e-3);
  g.manip_left = rng.Uniform(0, 1);
  g.manip_right = rng.Uniform(0, 1);
  g.cluster_volume = rng.Uniform(1e-9, 1e-4);
  for (int k = 0; k < kClusterExtents; k += 2) {
    g.cluster_extents[k] = -rng.Uniform(0, 0.1);
    g.cluster_extents[k + 1] = rng.Uniform(0, 0.1);
  }
  g.left_candidate = attempt * 2;
  g.right_candidate = attempt * 2 + 1;
  for (int c = 0; c < 12; ++c) {
    ContactRecord ct;
    ct.hand = c < 6 ? 'L' : 'R';
    ct.link = std::string(c < 6 ? "l_" : "r_") + "gripper_finger_link_" + std::to_string(c % 3);
    ct.p_OQ_O = Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    ct.n_O = rng.UnitVector();
    g.contacts.push_back(std::move(ct));
  }
  return g;
}

// Runs SQL on a raw connection; false (and nothing done) on error.
bool RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  bool ok = sqlite3_open(path.c_str(), &db) == SQLITE_OK &&
            sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  return ok;
}

// Bytes per grasp of the file's parts (SQLite's dbstat table: every page, its b-tree's name), as
// counters: grasps table, its two indices (UNIQUE, epsilon), the R*Tree's three tables, the rest.
void SpaceCounters(const std::string& path, int64_t grasps, benchmark::State& state) {
  sqlite3* db = nullptr;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK &&
      sqlite3_prepare_v2(db, "SELECT name, sum(pgsize) FROM dbstat GROUP BY name", -1, &st, nullptr) == SQLITE_OK) {
    double table = 0, index = 0, rtree = 0, other = 0;
    while (sqlite3_step(st) == SQLITE_ROW) {
      const std::string name = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
      const double bytes = sqlite3_column_double(st, 1);
      if (name == "grasps") {
        table += bytes;
      } else if (name.rfind("sqlite_autoindex_grasps", 0) == 0 || name == "grasps_object_epsilon") {
        index += bytes;
      } else if (name.rfind("grasps_coa_rtree", 0) == 0) {
        rtree += bytes;
      } else {
        other += bytes;
      }
    }
    const double n = static_cast<double>(std::max<int64_t>(grasps, 1));
    state.counters["B/grasp: row"] = table / n;
    state.counters["B/grasp: indices"] = index / n;
    state.counters["B/grasp: rtree"] = rtree / n;
    state.counters["B/grasp: rest"] = other / n;
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
}

// One iteration = one InsertGrasps call (one transaction) of state.range(0) grasps.
void BM_InsertGrasps(benchmark::State& state) {
  const int64_t batch = state.range(0);
  const std::string path = ScratchPath("insert_" + std::to_string(batch));
  int64_t total = 0;
  double cpu_s = 0;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    const Ids ids = SeedDb(db);
    Rng rng(1);
    int64_t attempt = 0;
    for (auto _ : state) {
      state.PauseTiming();
      std::vector<GraspRecord> grasps;
      for (int64_t i = 0; i < batch; ++i) grasps.push_back(MakeGrasp(rng, ids, attempt++));
      state.ResumeTiming();
      const double c0 = ProcessCpuSeconds();
      db.InsertGrasps(grasps);
      cpu_s += ProcessCpuSeconds() - c0;
    }
    total = db.CountGrasps();
  }  // closed: WAL checkpointed into the main file
  state.counters["grasps/s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["grasps/cpu_s"] = static_cast<double>(total) / cpu_s;
  state.counters["bytes/grasp"] =
      static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(std::max<int64_t>(total, 1));
  if (batch == 1000) SpaceCounters(path, total, state);
  RemoveDb(path);
}
BENCHMARK(BM_InsertGrasps)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

// What the per-row extras cost: batches of 1000 as BM_InsertGrasps/1000 into a file whose R*Tree
// insert trigger (state.range(0) bit 0) and/or epsilon index (bit 1) were dropped first. The UNIQUE
// (run_id, object_id, attempt) index cannot be dropped: the insert's ON CONFLICT clause needs it.
void BM_InsertCost(benchmark::State& state) {
  const int drop = static_cast<int>(state.range(0));
  const std::string path = ScratchPath("cost_" + std::to_string(drop));
  int64_t total = 0;
  double cpu_s = 0;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    const Ids ids = SeedDb(db);
    std::string sql;
    if (drop & 1) sql += "DROP TRIGGER grasps_coa_rtree_insert;";
    if (drop & 2) sql += "DROP INDEX grasps_object_epsilon;";
    if (!sql.empty() && !RawExec(path, sql)) {
      state.SkipWithError("cannot drop the trigger / index");
      return;
    }
    Rng rng(1);
    int64_t attempt = 0;
    for (auto _ : state) {
      state.PauseTiming();
      std::vector<GraspRecord> grasps;
      for (int64_t i = 0; i < 1000; ++i) grasps.push_back(MakeGrasp(rng, ids, attempt++));
      state.ResumeTiming();
      const double c0 = ProcessCpuSeconds();
      db.InsertGrasps(grasps);
      cpu_s += ProcessCpuSeconds() - c0;
    }
    total = db.CountGrasps();
  }
  state.counters["grasps/s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["grasps/cpu_s"] = static_cast<double>(total) / cpu_s;
  state.counters["bytes/grasp"] =
      static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(std::max<int64_t>(total, 1));
  RemoveDb(path);
}
BENCHMARK(BM_InsertCost)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime();

// GraspWriter end to end: state.range(0) producer threads push 10-grasp chunks; one iteration =
// 10000 grasps pushed and flushed (includes queueing and sorting, excludes record generation).
void BM_GraspWriter(benchmark::State& state) {
  const int producers = static_cast<int>(state.range(0));
  const std::string path = ScratchPath("writer_" + std::to_string(producers));
  Ids ids;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    ids = SeedDb(db);
  }
  constexpr int kPerIteration = 10000, kChunk = 10;
  int64_t total = 0, transactions = 0;
  double cpu_s = 0;
  {
    GraspWriter writer(path, GraspWriterOptions{1000, 100000});
    Rng rng(2);
    int64_t attempt = 0;
    for (auto _ : state) {
      state.PauseTiming();
      std::vector<std::vector<GraspRecord>> chunks;
      for (int i = 0; i < kPerIteration / kChunk; ++i) {
        std::vector<GraspRecord> c;
        for (int k = 0; k < kChunk; ++k) c.push_back(MakeGrasp(rng, ids, attempt++));
        chunks.push_back(std::move(c));
      }
      state.ResumeTiming();
      const double c0 = ProcessCpuSeconds();
      std::vector<std::thread> threads;
      for (int t = 0; t < producers; ++t) {
        threads.emplace_back([&, t] {
          for (size_t i = t; i < chunks.size(); i += producers) writer.Push(std::move(chunks[i]));
        });
      }
      for (auto& th : threads) th.join();
      writer.Flush();
      cpu_s += ProcessCpuSeconds() - c0;
    }
    const GraspWriterStats st = writer.Close();
    total = st.inserted;
    transactions = st.transactions;
  }
  state.counters["grasps/s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["grasps/cpu_s"] = static_cast<double>(total) / cpu_s;
  state.counters["grasps/tx"] = static_cast<double>(total) / std::max<int64_t>(transactions, 1);
  RemoveDb(path);
}
BENCHMARK(BM_GraspWriter)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Reading back: ReadGrasps of 10000 grasps with contacts (one iteration).
void BM_ReadGrasps(benchmark::State& state) {
  const std::string path = ScratchPath("read");
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
    const Ids ids = SeedDb(db);
    Rng rng(3);
    std::vector<GraspRecord> grasps;
    for (int i = 0; i < 10000; ++i) grasps.push_back(MakeGrasp(rng, ids, i));
    db.InsertGrasps(grasps);
  }
  GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  const int64_t object = db.ListObjects().at(0).id;
  int64_t n = 0;
  double cpu_s = 0;
  for (auto _ : state) {
    const double c0 = ProcessCpuSeconds();
    n += static_cast<int64_t>(db.ReadGrasps(object).size());
    cpu_s += ProcessCpuSeconds() - c0;
  }
  state.counters["grasps/cpu_s"] = static_cast<double>(n) / cpu_s;
  state.counters["grasps/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
  RemoveDb(path);
}
BENCHMARK(BM_ReadGrasps)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace bigrasp::db

BENCHMARK_MAIN();
