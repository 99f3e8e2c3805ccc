// Reachability map harness (documented in docs/bench/reach.md). Modes:
//   reach_bench speed    [--samples N]          samples/s of the map builds, 1 and 2 threads, plain
//                                               and batched/bucketed (same cells, checked)
//   reach_bench lookup [--map FILE]             time per Count / CountNear / ReachableCandidates and
//                                               memory, compact cell table vs CountTable (a 4 M-sample
//                                               arms map built here, or FILE)
//   reach_bench accuracy [--ik-poses N]         recall / precision against IK ground truth for a
//                                               few resolutions and sample counts
// Robot: data/robots/armar3/armar3.json. Output: markdown table rows on stdout.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "core/rng.h"
#include "kinematics/ik.h"
#include "kinematics/robot_profile.h"
#include "reach/reach_map.h"
#include "reach/robot_maps.h"

using namespace bigrasp;

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double CpuNow() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

const RobotProfile& Profile() {
  static const RobotProfile p =
      RobotProfile::Load(std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json");
  return p;
}

ReachMap Build(ReachChainKind kind, double cell, int divisions, uint64_t samples, uint64_t seed, int threads) {
  RobotReachOptions opt;
  opt.build.samples = samples;
  opt.build.seed = seed;
  opt.build.threads = threads;
  opt.cell_size = cell;
  opt.orientation_divisions = divisions;
  return BuildRobotReachMap(Profile(), kind, opt);
}

// Map build only (no file I/O), the default grid per chain, 1 and 2 threads, two ways in one run:
// the plain path (per-sample FK, per-thread hash tables merged) and the default (FK four samples
// at a time, bucketed counting). Both maps must have the same cells (checked).
int Speed(uint64_t samples) {
  std::printf("| chain | DoF | counting | threads | samples | wall s | samples/s (wall) | CPU s | samples/s per CPU s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (ReachChainKind kind : {ReachChainKind::kArms, ReachChainKind::kBase}) {
    const Chain chain = ReachChain(Profile(), kind);
    const ReachDefaults d = DefaultReachSettings(kind);
    const ReachGrid grid = ReachGridForChain(chain, d.cell_size, d.orientation_divisions);
    std::vector<std::pair<uint64_t, uint32_t>> reference;
    for (bool plain : {true, false}) {
      for (int threads : {1, 2}) {
        ReachBuildOptions opt;
        opt.samples = samples;
        opt.seed = 1;
        opt.threads = threads;
        opt.hash_tables = plain;
        const double t0 = Now(), c0 = CpuNow();
        const ReachMap map = plain ? ReachMap::Build(grid, {}, ChainPoseSampler(chain), opt)
                                   : ReachMap::Build(grid, {}, ChainPoseBatchSampler(chain), opt);
        const double wall = Now() - t0, cpu = CpuNow() - c0;
        std::printf("| %s | %d | %s | %d | %llu | %.2f | %.3gM | %.2f | %.3gM |\n", ReachChainName(kind),
                    chain.dof(), plain ? "plain: per-sample FK, hash tables merged" : "batched FK, buckets",
                    threads, static_cast<unsigned long long>(samples), wall, samples / wall / 1e6, cpu,
                    samples / cpu / 1e6);
        std::fflush(stdout);
        const auto cells = map.SortedCells();
        if (reference.empty()) {
          reference = cells;
        } else if (cells != reference) {
          std::fprintf(stderr, "reach_bench speed: the %s map differs between counting paths or threads\n",
                       ReachChainName(kind));
          return 1;
        }
      }
    }
  }
  std::printf("\nAll four builds of each chain gave the same cells.\n");
  return 0;
}

// Lookups on one map, its cells in the compact table (what Build and Load give) and in the
// CountTable it replaced (the reference twin), in one run: same answers (checked), time and memory.
int Lookup(const std::string& map_path) {
  const ReachDefaults d = DefaultReachSettings(ReachChainKind::kArms);
  ReachMap map = map_path.empty()
                     ? Build(ReachChainKind::kArms, d.cell_size, d.orientation_divisions, 4000000, 1, 0)
                     : ReachMap::Load(map_path);
  const Chain chain = ReachChain(Profile(), ReachChainKind::kArms);
  const PoseSampler sampler = ChainPoseSampler(chain)();
  std::vector<Pose> poses(200000);
  Rng rng(77);
  for (Pose& X : poses) sampler(rng, &X);
  std::printf("map: %s, %zu cells, %llu samples\n\n", map_path.empty() ? "built here" : map_path.c_str(),
              map.num_cells(), static_cast<unsigned long long>(map.info().samples));
  // CPU time, not wall time: the measurement machine is shared.
  std::printf("| cell table | memory MiB | Count CPU ns/pose | CountNear (27 x 7 cells) CPU ns/pose | "
              "ReachableCandidates (neighbours on) CPU ns/pose |\n|---|---|---|---|---|\n");
  std::vector<uint64_t> sums;
  for (bool compact : {true, false}) {
    map.UseCompactCells(compact);
    uint64_t sink = 0;
    auto Now = CpuNow;
    double t0 = Now();
    for (const Pose& X : poses) sink += map.Count(X);
    const double count_ns = (Now() - t0) / poses.size() * 1e9;
    t0 = Now();
    for (const Pose& X : poses) sink += 1000 * map.CountNear(X);
    const double near_ns = (Now() - t0) / poses.size() * 1e9;
    t0 = Now();
    const auto idx = ReachableCandidates(map, Pose::Identity(), poses);
    const double cand_ns = (Now() - t0) / poses.size() * 1e9;
    sums.push_back(sink * 1000003 + idx.size());
    std::printf("| %s | %.0f | %.0f | %.0f | %.0f |\n",
                compact ? "CompactCountTable (6-byte slots, <= 80 % full)" : "CountTable (16-byte slots, <= 50 % full)",
                map.memory_bytes() / 1048576.0, count_ns, near_ns, cand_ns);
  }
  if (sums[0] != sums[1]) {
    std::fprintf(stderr, "reach_bench lookup: the two tables answered differently\n");
    return 1;
  }
  std::printf("\nBoth tables gave the same counts for every pose.\n");

  // The planner's filter (Algorithm 1, line 3) on poses it mostly rejects: uniform positions in the
  // grid box, uniform rotations; IsReachable with the neighbour tolerance, with and without the
  // position bits and orientation groups (same answers, checked).
  map.UseCompactCells(true);
  const ReachGrid& g = map.grid();
  std::vector<Pose> uniform(200000);
  Rng urng(78);
  for (Pose& X : uniform) {
    X = Pose::Identity();
    X.linear() = urng.UniformRotation().toRotationMatrix();
    for (int k = 0; k < 3; ++k) X.translation()[k] = urng.Uniform(g.lower[k], g.upper[k]);
  }
  std::printf("\n| probes (IsReachable, neighbours on) | position bits + orientation groups | reachable | CPU ns/pose |\n"
              "|---|---|---|---|\n");
  std::vector<size_t> answers;
  for (bool filters : {false, true}) {
    map.UsePositionBits(filters);
    for (const bool fk : {false, true}) {
      const std::vector<Pose>& set = fk ? poses : uniform;
      const double t0 = CpuNow();
      size_t reachable = 0;
      for (const Pose& X : set) reachable += map.IsReachable(X);
      const double ns = (CpuNow() - t0) / set.size() * 1e9;
      answers.push_back(reachable);
      std::printf("| %s | %s | %.1f %% | %.0f |\n", fk ? "FK poses (reachable by construction)" : "uniform in the grid box",
                  filters ? "on" : "off", 100.0 * reachable / set.size(), ns);
    }
  }
  if (answers[0] != answers[2] || answers[1] != answers[3]) {
    std::fprintf(stderr, "reach_bench lookup: the filters changed an answer\n");
    return 1;
  }
  std::printf("\nThe filters changed no answer.\n");
  return 0;
}

int Accuracy(int ik_poses, uint64_t max_samples) {
  const Chain chain = ReachChain(Profile(), ReachChainKind::kArms);
  const PoseSampler sampler = ChainPoseSampler(chain)();
  // Recall set: FK of random joints (reachable by construction), independent of the map's seeds.
  std::vector<Pose> reachable(20000);
  Rng rng(2024);
  for (Pose& X : reachable) sampler(rng, &X);

  struct Res { double cell; int n; };
  const std::vector<Res> resolutions = {{0.10, 6}, {0.075, 8}, {0.05, 8}};
  std::printf("| cell m | SO(3) n (bins) | samples | cells | recall (cell) | recall (+neighbours) | "
              "marked of random poses (+neighbours) | precision (+neighbours, IK) | file MB |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Res& r : resolutions) {
    const ReachGrid grid = ReachGridForChain(chain, r.cell, r.n);
    ReachMap map(grid, {});
    uint64_t have = 0;
    uint64_t step_seed = 1;
    for (uint64_t target = 2000000; target <= max_samples; target *= 4) {
      ReachBuildOptions opt;
      opt.samples = target - have;
      opt.seed = 1000 + step_seed++;  // independent chunks; merging adds counts
      opt.threads = 0;
      map.Merge(ReachMap::Build(grid, {}, ChainPoseSampler(chain), opt));
      have = target;
      ReachQuery strict, near;
      strict.neighbours = false;
      int hit = 0, hit_near = 0;
      for (const Pose& X : reachable) {
        hit += map.IsReachable(X, strict);
        hit_near += map.IsReachable(X, near);
      }
      // Precision: uniform random poses in the grid box; of those the map marks (with
      // neighbours), how many does IK solve (a few restarts)?
      Rng prng(555);
      int marked = 0, tried = 0, solved = 0, drawn = 0;
      ChainWorkspace ws(chain);
      IkOptions ik;
      ik.max_iterations = 600;
      ik.iterations_per_attempt = 60;
      ik.use_start = false;
      ik.tol_position = 1e-3;
      ik.tol_rotation = 1e-2;
      while (tried < ik_poses && drawn < 200000) {
        ++drawn;
        Pose X = Pose::Identity();
        X.linear() = prng.UniformRotation().toRotationMatrix();
        for (int k = 0; k < 3; ++k) X.translation()[k] = prng.Uniform(grid.lower[k], grid.upper[k]);
        if (!map.IsReachable(X, near)) continue;
        ++marked;
        ++tried;
        VecX q = chain.MidQ();
        Rng ik_rng = Rng::ForStream(9, tried);
        solved += SolveIk(chain, X, ik, ik_rng, ws, &q).ok();
      }
      map.Save("/tmp/reach_accuracy_tmp.reach");
      const double mb = static_cast<double>(std::filesystem::file_size("/tmp/reach_accuracy_tmp.reach")) / 1e6;
      std::printf("| %.3f | %d (%.1f deg) | %lluM | %zu | %.1f%% | %.1f%% | %.1f%% | %.1f%% (%d/%d) | %.1f |\n",
                  r.cell, r.n, 180.0 / r.n, static_cast<unsigned long long>(have / 1000000), map.num_cells(),
                  100.0 * hit / reachable.size(), 100.0 * hit_near / reachable.size(),
                  100.0 * marked / drawn, tried ? 100.0 * solved / tried : 0.0, solved, tried, mb);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: reach_bench speed|lookup|accuracy [--samples N] [--ik-poses N] [--map FILE]\n");
    return 2;
  }
  const std::string mode = argv[1];
  uint64_t samples = 4000000;
  int ik_poses = 200;
  std::string map_path;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--map")) map_path = argv[i + 1];
    if (!std::strcmp(argv[i], "--samples")) samples = std::stoull(argv[i + 1]);
    if (!std::strcmp(argv[i], "--ik-poses")) ik_poses = std::stoi(argv[i + 1]);
  }
  if (mode == "speed") return Speed(samples);
  if (mode == "lookup") return Lookup(map_path);
  if (mode == "accuracy") return Accuracy(ik_poses, samples);
  std::fprintf(stderr, "reach_bench: unknown mode '%s'\n", mode.c_str());
  return 2;
}
