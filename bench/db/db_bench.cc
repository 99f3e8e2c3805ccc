// Grasp database write throughput: grasps/s (12 contacts each) for InsertGrasps batches of 100 and
// 1000 and through the GraspWriter, plus file size per grasp. Results: docs/bench/db.md.
// Run: build/bench/bench_db [--benchmark_filter=...]  (writes scratch files under /tmp by default;
// set BIGRASP_BENCH_DIR to put them elsewhere, e.g. on the disk that will hold real databases).
#include <benchmark/benchmark.h>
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
  RemoveDb(path);
}
BENCHMARK(BM_InsertGrasps)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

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
