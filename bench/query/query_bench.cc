// Query latency harness (docs/bench/query.md). Replicates the real planned grasps of a source
// database into a big database with GraspDb::InsertGrasps: `copies` copies per object name, each
// copy rotated about the object's z axis by a seeded random angle (latency fodder, not valid grasps;
// the vase is close to rotationally symmetric), under `objects` object names. Then times RunQuery
// (R*Tree and brute force) for one object pose and BasePlacement; prints a markdown table.
//
// usage: query_bench SRC.db OBJECT BASE.reach ROBOT.json BIG.db [copies=10000] [objects=4] [reps=20] [verify]
// With `verify` (the scale benchmarks) it also times GraspDb::Verify (what `db verify` runs) on the
// big database; the file size and insert rate are printed either way.
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/pose.h"
#include "core/rng.h"
#include "db/grasp_db.h"
#include "query/query.h"
#include "kinematics/chain.h"
#include "reach/robot_maps.h"

using namespace bigrasp;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Nearest-rank percentile (p in (0, 100]): with fewer than 100 values p99 is the maximum.
double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::min(v.size(), std::max<size_t>(1, rank)) - 1];
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Wall and CPU seconds (of this thread: the query runs on it) of each run. On a loaded machine the
// wall time includes waiting for a core; the CPU time is what carries over to an idle one.
struct Timings {
  std::vector<double> wall, cpu;
  void Append(const Timings& o) {
    wall.insert(wall.end(), o.wall.begin(), o.wall.end());
    cpu.insert(cpu.end(), o.cpu.begin(), o.cpu.end());
  }
};

template <typename F>
Timings Time(int reps, F&& f) {
  Timings t;
  for (int i = 0; i < reps; ++i) {
    const double c0 = ThreadCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    t.cpu.push_back(ThreadCpuSeconds() - c0);
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s SRC.db OBJECT BASE.reach ROBOT.json BIG.db [copies] [objects] [reps]\n", argv[0]);
    return 2;
  }
  try {
    const std::string src = argv[1], object = argv[2], map_path = argv[3], robot = argv[4], big = argv[5];
    const int copies = argc > 6 ? std::atoi(argv[6]) : 10000;
    const int objects = argc > 7 ? std::atoi(argv[7]) : 4;
    const int reps = argc > 8 ? std::atoi(argv[8]) : 20;
    const RobotProfile profile = RobotProfile::Load(robot);
    ReachMap map = LoadRobotReachMap(map_path, profile, ReachChainKind::kBase);

    std::vector<db::GraspRecord> real;
    db::RobotRecord robot_rec;
    {
      const db::GraspDb s = db::GraspDb::Open(src, db::OpenMode::kReadOnly);
      const auto obj = s.FindObject(object);
      if (!obj) Fail("bench: no object '", object, "' in '", src, "'");
      real = s.ReadGrasps(obj->id);
      robot_rec = s.ListRobots().front();
    }
    if (real.empty()) Fail("bench: no grasps of '", object, "'");
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(big + suffix);
    const auto tb = std::chrono::steady_clock::now();
    {
      db::GraspDb out = db::GraspDb::Open(big, db::OpenMode::kCreate);
      robot_rec.id = 0;
      db::RunRecord run;
      run.robot_id = out.UpsertRobot(robot_rec);
      const int64_t run_id = out.BeginRun(run);
      for (int o = 0; o < objects; ++o) {
        db::ObjectRecord orec;
        orec.name = o == 0 ? object : object + "_copy" + std::to_string(o);
        orec.mesh_path = "replicated";
        orec.mesh_sha256 = std::string(64, '0');
        const int64_t object_id = out.UpsertObject(orec);
        std::vector<db::GraspRecord> batch;
        for (int c = 0; c < copies; ++c) {
          db::GraspRecord g = real[c % real.size()];
          Rng rng = Rng::ForStream(7, static_cast<uint64_t>(o) * copies + c);
          const Pose X_OOr = PoseFromXyzRpy(Vec3::Zero(), Vec3(0, 0, c < static_cast<int>(real.size()) ? 0.0 : rng.Uniform(0, 2 * M_PI)));
          g.X_OC = db::PoseRecord::FromPose(X_OOr * g.X_OC.ToPose());
          g.X_OL = db::PoseRecord::FromPose(X_OOr * g.X_OL.ToPose());
          g.X_OR = db::PoseRecord::FromPose(X_OOr * g.X_OR.ToPose());
          g.id = 0;
          g.run_id = run_id;
          g.object_id = object_id;
          g.attempt = c;
          batch.push_back(g);
        }
        out.InsertGrasps(batch);
      }
    }
    const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
    const bool verify = argc > 9 && std::string(argv[9]) == "verify";

    const db::GraspDb gdb = db::GraspDb::Open(big, db::OpenMode::kReadOnly);
    // The object pose at which the first real grasp is exactly where the planner put the body
    // (base chain at zero): X_BO = X_BC(0) * X_OC^-1.
    const Chain base = profile.BaseChain();
    ChainWorkspace bws(base);
    const Pose X_BO = ChainForward(base, VecX::Zero(base.dof()), bws) * real.front().X_OC.ToPose().inverse();
    query::QueryOptions qo;
    qo.object = object;
    // Kept between queries, as an online system would (see QueryOptions::base_bounds_B).
    const auto tbounds = std::chrono::steady_clock::now();
    qo.base_bounds_B = query::ReachedPositionBounds(map);
    const double bounds_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tbounds).count();
    query::QueryResult r;
    const auto t_fast = Time(reps, [&] { r = query::RunQuery(gdb, profile, map, X_BO, qo); });
    // The same query without the map's position bits (ReachMap::UsePositionBits(false): every probe
    // computes its rotation, orientation cell and lookup), timed interleaved with the default so
    // both see the same machine load; the hits must be the same.
    query::QueryResult r_nobits, r_bits;
    Timings t_nobits, t_bits;
    for (int i = 0; i < reps; ++i) {
      map.UsePositionBits(false);
      t_nobits.Append(Time(1, [&] { r_nobits = query::RunQuery(gdb, profile, map, X_BO, qo); }));
      map.UsePositionBits(true);
      t_bits.Append(Time(1, [&] { r_bits = query::RunQuery(gdb, profile, map, X_BO, qo); }));
    }
    if (r_nobits.hits.size() != r_bits.hits.size()) Fail("bench: position bits change the query's hits");
    for (size_t i = 0; i < r_bits.hits.size(); ++i) {
      if (r_nobits.hits[i].grasp_id != r_bits.hits[i].grasp_id ||
          r_nobits.hits[i].reachable_probes != r_bits.hits[i].reachable_probes)
        Fail("bench: position bits change the query's hits");
    }
    query::QueryOptions qs = qo;
    qs.use_rtree = false;
    query::QueryResult rs;
    const auto t_scan = Time(std::max(3, reps / 4), [&] { rs = query::RunQuery(gdb, profile, map, X_BO, qs); });
    query::QueryOptions q13 = qo;
    q13.probes = 13;
    query::QueryResult r13;
    const auto t_13 = Time(reps, [&] { r13 = query::RunQuery(gdb, profile, map, X_BO, q13); });
    query::QueryOptions qs13 = qs;
    qs13.probes = 13;
    query::QueryResult rs13;
    const auto t_s13 = Time(reps, [&] { rs13 = query::RunQuery(gdb, profile, map, X_BO, qs13); });
    query::QueryOptions q25 = qo;
    q25.probes = 25;
    query::QueryResult r25;
    const auto t_25 = Time(reps, [&] { r25 = query::RunQuery(gdb, profile, map, X_BO, q25); });
    // A far pose (1 m further along x): the R*Tree box misses most grasps.
    const Pose X_BO_far = PoseFromXyzRpy(Vec3(1.0, 0.0, 0.0), Vec3::Zero()) * X_BO;
    query::QueryResult rf;
    const auto t_far = Time(reps, [&] { rf = query::RunQuery(gdb, profile, map, X_BO_far, qo); });

    query::PlacementOptions po;
    po.query.object = object;
    query::PlacementResult pr;
    const Pose X_WO = X_BO;
    const auto t_place = Time(3, [&] { pr = query::BasePlacement(gdb, profile, map, X_WO, po); });

    const double n_grasps = static_cast<double>(objects) * copies;
    const double file_bytes = static_cast<double>(std::filesystem::file_size(big));
    std::printf("database: %d objects x %d grasps (%zu real grasps replicated), built in %.1f s "
                "(%.0f grasps/s, record generation included, %d grasps per transaction); file %.3f GB, "
                "%.0f bytes per grasp (contacts, indexes and R*Tree included); "
                "base map %zu cells, ReachedPositionBounds %.1f ms (once)\n\n",
                objects, copies, real.size(), build_s, n_grasps / build_s, copies, file_bytes / 1e9,
                file_bytes / n_grasps, map.num_cells(), 1e3 * bounds_s);
    if (verify) {
      std::vector<std::string> problems;
      const auto tv = Time(1, [&] { problems = gdb.Verify(); });
      std::printf("GraspDb::Verify (db verify): %.1f s wall, %.1f s CPU, %zu problem(s)%s%s\n\n", tv.wall.front(),
                  tv.cpu.front(), problems.size(),
                  problems.empty() ? "" : "; first: ", problems.empty() ? "" : problems.front().c_str());
    }
    std::printf("| case | grasps of object | R*Tree used | tested after R*Tree | reachable | median (ms) | p99 (ms) | min (ms) | median CPU (ms) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    // The "R*Tree used" column and the far row's label follow the measured stats, not the case's intent:
    // with use_rtree on the query chooses R*Tree or scan by cost (QueryStats::rtree_used), with it off
    // it always scans.
    auto rtree_label = [](const query::QueryOptions& o, const query::QueryResult& q) -> const char* {
      if (!o.use_rtree) return "no (use_rtree off)";
      return q.stats.rtree_used ? "yes" : "no (scan cheaper)";
    };
    auto row = [&](const std::string& name, const query::QueryOptions& o, const query::QueryResult& q,
                   const Timings& tt) {
      const std::vector<double>& t = tt.wall;
      std::printf("| %s | %lld | %s | %lld | %lld | %.1f | %.1f | %.1f | %.1f |\n", name.c_str(),
                  static_cast<long long>(q.stats.object_grasps), rtree_label(o, q),
                  static_cast<long long>(q.stats.candidates), static_cast<long long>(q.stats.reachable),
                  1e3 * Median(t), 1e3 * Percentile(t, 99), 1e3 * *std::min_element(t.begin(), t.end()),
                  1e3 * Median(tt.cpu));
    };
    row("query, R*Tree allowed, 45 probes", qo, r, t_fast);
    row("query, 45 probes, without the map's position bits (interleaved pair: before)", qo, r_nobits, t_nobits);
    row("query, 45 probes, with the map's position bits (interleaved pair: after)", qo, r_bits, t_bits);
    row("query, brute-force scan, 45 probes", qs, rs, t_scan);
    row("query, R*Tree allowed, 25 probes", q25, r25, t_25);
    row("query, R*Tree allowed, 13 probes", q13, r13, t_13);
    row("query, brute-force scan, 13 probes", qs13, rs13, t_s13);
    const bool far_cut = rf.stats.rtree_used && rf.stats.candidates < rf.stats.object_grasps;
    row(std::string("query, object 1 m further away, 45 probes (") +
            (far_cut ? "R*Tree cuts" : rf.stats.rtree_used ? "R*Tree used, cuts nothing" : "scan cheaper") + ")",
        qo, rf, t_far);
    std::printf("| base placement %dx%d grid, %d yaws, 13 probes | %lld | - | %lld (reachable from some x,y) | best %d | %.1f | %.1f | %.1f | %.1f |\n",
                pr.nx, pr.ny, po.yaws, static_cast<long long>(pr.grasps), static_cast<long long>(pr.reachable_somewhere),
                pr.ranked.empty() ? 0 : pr.ranked.front().reachable_grasps, 1e3 * Median(t_place.wall),
                1e3 * Percentile(t_place.wall, 99), 1e3 * *std::min_element(t_place.wall.begin(), t_place.wall.end()),
                1e3 * Median(t_place.cpu));
  } catch (const Error& e) {
    std::fprintf(stderr, "query_bench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
