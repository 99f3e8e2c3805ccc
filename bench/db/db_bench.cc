// Grasp database write throughput: grasps/s (12 contacts, 20 joints each) for InsertGrasps batches
// of 1 to 1000 and through the GraspWriter, the file size per grasp and where it goes (dbstat), and
// what SQLite's parts of an insert cost (row, UNIQUE, epsilon index, R*Tree rows, R*Tree trigger).
// Results: docs/bench/db.md.
// Run: build/bench/bench_db [--benchmark_filter=...]  (writes scratch files under /tmp by default;
// set BIGRASP_BENCH_DIR to put them elsewhere, e.g. on the disk that will hold real databases).
#include <benchmark/benchmark.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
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
  state.counters["us/grasp (cpu)"] = 1e6 * cpu_s / static_cast<double>(std::max<int64_t>(total, 1));
  state.counters["bytes/grasp"] =
      static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(std::max<int64_t>(total, 1));
  if (batch == 1000) SpaceCounters(path, total, state);
  RemoveDb(path);
}
BENCHMARK(BM_InsertGrasps)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

// What SQLite's side of a grasp insert costs, part by part: raw SQLite (no GraspDb, no encoding or
// validation) on the schema-4 file, the production INSERT statement with blobs of the production
// sizes (160-byte joints, 96-byte extents, 324-byte contacts) bound SQLITE_STATIC, 1000 grasps per
// transaction, p_OC and epsilon random. state.range(0):
//   0  as GraspDb does it (schema 7): triggers off on the connection, one R*Tree group row per 32
//      grasps (box, object range and id list) inserted after the batch (the grasps in batch order, not in Morton
//      order: the cost of the row, not of the grouping, which GraspDb adds)
//   1  no R*Tree rows at all
//   2  as 0 without the epsilon index
//   3  one R*Tree row per grasp through the schema's insert trigger, fired per row (what another
//      writer gets; GraspDb before schema 4's change)
//   4  the bare row: no R*Tree, no epsilon index, a grasps table without UNIQUE, plain INSERT
//   5  one R*Tree row per grasp inserted after the batch (GraspDb at schema 5)
// So 0 - 1 = the R*Tree, 0 - 2 = the epsilon index, 1 - 4 (minus the epsilon index) = UNIQUE, 5 - 0
// = what grouping saves, and BM_InsertGrasps/1000 - 0 = GraspDb's own work (validation, joint order,
// link names, encoding).
void BM_InsertCost(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  const std::string path = ScratchPath("cost_" + std::to_string(variant));
  Ids ids;
  {
    GraspDb db = GraspDb::Open(path, OpenMode::kCreate);  // the schema, 16 KiB pages, WAL
    ids = SeedDb(db);
  }
  sqlite3* db = nullptr;
  auto fail = [&](const char* what) {
    state.SkipWithError(what);
    sqlite3_close(db);
    RemoveDb(path);
  };
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) return fail("open");
  sqlite3_exec(db, "PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON", nullptr, nullptr, nullptr);
  if (variant != 3) sqlite3_db_config(db, SQLITE_DBCONFIG_ENABLE_TRIGGER, 0, nullptr);
  const std::string columns =
      "run_id, object_id, attempt, left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
      "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
      "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, joints, epsilon, gws_volume, manip_left, manip_right, "
      "cluster_volume, cluster_extents, left_candidate, right_candidate, left_kind, right_kind, rest_pose, contacts";
  std::string table = "grasps", setup;
  if (variant == 2) setup = "DROP INDEX grasps_object_epsilon;";
  if (variant == 4) {
    // The grasps table's columns and CHECKs without UNIQUE; no index, no trigger.
    std::string create = GraspDb::SchemaSql();
    const size_t a = create.find("CREATE TABLE grasps (");
    create = create.substr(a, create.find("\n);", a) + 3 - a);
    const size_t u = create.find(",\n  UNIQUE (run_id, object_id, attempt)");
    create = create.substr(0, u) + create.substr(create.find('\n', u + 2));
    create.replace(0, std::string("CREATE TABLE grasps").size(), "CREATE TABLE bare_grasps");
    setup = create + ";";
    table = "bare_grasps";
  }
  if (!setup.empty() && sqlite3_exec(db, setup.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK)
    return fail(sqlite3_errmsg(db));
  const std::string insert = "INSERT INTO " + table + " (" + columns +
                             ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                             "?, ?, ?, ?, ?, ?, ?, ?, ?, 'medial', 'medial', NULL, ?)" +
                             (variant == 4 ? "" : " ON CONFLICT (run_id, object_id, attempt) DO NOTHING");
  sqlite3_stmt* ins = nullptr;
  sqlite3_stmt* rt = nullptr;
  if (sqlite3_prepare_v3(db, insert.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &ins, nullptr) != SQLITE_OK ||
      sqlite3_prepare_v3(db,
                         "INSERT INTO grasps_coa_rtree (min_x, max_x, min_y, max_y, min_z, max_z, min_object, "
                         "max_object, object_id, ids) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?7, ?7, ?8)",
                         -1, SQLITE_PREPARE_PERSISTENT, &rt, nullptr) != SQLITE_OK) {
    return fail(sqlite3_errmsg(db));
  }
  const std::vector<unsigned char> joints(160, 0x3f), extents(96, 0x3f), contacts(324, 0x3f);
  Rng rng(1);
  int64_t attempt = 0, total = 0;
  double cpu_s = 0;
  struct Row {
    double v[26];
  };
  std::vector<Row> rows(1000);
  std::vector<int64_t> stored;
  for (auto _ : state) {
    state.PauseTiming();
    for (Row& r : rows)
      for (double& x : r.v) x = rng.Uniform(-1, 1);
    state.ResumeTiming();
    const double c0 = ProcessCpuSeconds();
    sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
    stored.clear();
    for (const Row& r : rows) {
      int i = 1;
      sqlite3_bind_int64(ins, i++, ids.run);
      sqlite3_bind_int64(ins, i++, ids.object);
      sqlite3_bind_int64(ins, i++, attempt++);
      for (int k = 0; k < 21; ++k) sqlite3_bind_double(ins, i++, r.v[k]);
      sqlite3_bind_blob(ins, i++, joints.data(), static_cast<int>(joints.size()), SQLITE_STATIC);
      for (int k = 21; k < 26; ++k) sqlite3_bind_double(ins, i++, std::abs(r.v[k]) + 1e-9);
      sqlite3_bind_blob(ins, i++, extents.data(), static_cast<int>(extents.size()), SQLITE_STATIC);
      sqlite3_bind_int64(ins, i++, 1);
      sqlite3_bind_int64(ins, i++, 2);
      sqlite3_bind_blob(ins, i++, contacts.data(), static_cast<int>(contacts.size()), SQLITE_STATIC);
      if (sqlite3_step(ins) != SQLITE_DONE) return fail(sqlite3_errmsg(db));
      sqlite3_reset(ins);
      stored.push_back(sqlite3_last_insert_rowid(db));
    }
    if (variant == 0 || variant == 2 || variant == 5) {
      const size_t group = variant == 5 ? 1 : 32;
      for (size_t k = 0; k < rows.size(); k += group) {
        const size_t end = std::min(rows.size(), k + group);
        for (int d = 0; d < 3; ++d) {  // coa_x..z
          double lo = rows[k].v[14 + d], hi = lo;
          for (size_t j = k + 1; j < end; ++j) {
            lo = std::min(lo, rows[j].v[14 + d]);
            hi = std::max(hi, rows[j].v[14 + d]);
          }
          sqlite3_bind_double(rt, 1 + 2 * d, lo);
          sqlite3_bind_double(rt, 2 + 2 * d, hi);
        }
        sqlite3_bind_int64(rt, 7, ids.object);
        std::string list;  // the group's ids as decimal text (the schema's format)
        for (size_t j = k; j < end; ++j) list += (j > k ? "," : "") + std::to_string(stored[j]);
        sqlite3_bind_text(rt, 8, list.c_str(), static_cast<int>(list.size()), SQLITE_TRANSIENT);
        if (sqlite3_step(rt) != SQLITE_DONE) return fail(sqlite3_errmsg(db));
        sqlite3_reset(rt);
      }
    }
    if (sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) return fail(sqlite3_errmsg(db));
    cpu_s += ProcessCpuSeconds() - c0;
    total += static_cast<int64_t>(rows.size());
  }
  sqlite3_finalize(ins);
  sqlite3_finalize(rt);
  sqlite3_close(db);
  state.counters["grasps/s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["grasps/cpu_s"] = static_cast<double>(total) / cpu_s;
  state.counters["us/grasp (cpu)"] = 1e6 * cpu_s / static_cast<double>(std::max<int64_t>(total, 1));
  RemoveDb(path);
}
BENCHMARK(BM_InsertCost)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();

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
