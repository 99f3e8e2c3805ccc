// Reproduces the paper's Table I side by side: 100 valid bimanual grasps per object with 1 and 2
// threads (default settings: nullspace manipulability optimiser), plus the faithful Algorithm 2
// (optimizer = paper) on fewer grasps. Prints the page body (markdown tables) to stdout and writes a
// bar chart OUT/table1.png; docs/bench/table1.md is written by scripts/bench.sh from that output.
//
// Usage: bench_table1 [--grasps N] [--paper-grasps M] [--arms-map FILE] [--out DIR (docs/bench)]
//                     [--case "LABEL|PATH|SCALE|PAPER_ROW"]...
// PAPER_ROW names the paper's Table I row the object is set against: vase, bicycle or none. Without
// --case the four default cases (bundled vase and bicycle, shared vase_aws_collision x2 and
// bicycle_pybullet x0.62) are run, each with its row stated in the case table below.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/version.h"
#include "planner/object_setup.h"
#include "planner/planner.h"
#include "reach/robot_maps.h"
#include "render/colormap.h"
#include "render/draw2d.h"
#include "render/image.h"

using namespace bigrasp;

namespace {

// One row of the paper's Table I (Vahrenkamp et al. 2011), per object.
struct PaperRow {
  std::string name;  // "vase", "bicycle", "none"
  int ms_per_grasp = 0;  // "planning one bimanual grasp", ms
  const char* cands = "-";
  const char* hyp = "-";
  const char* cluster_ms = "-";
  const char* wrench_ms = "-";
  const char* collision_ms = "-";
};

PaperRow PaperRowNamed(const std::string& name) {
  if (name == "vase") return {"vase", 821, "1399", "1.9", "79", "22", "2.5"};
  if (name == "bicycle") return {"bicycle", 5321, "10232", "3.7", "52", "17", "0.9"};
  if (name == "none") return {"none"};
  throw std::runtime_error("bench_table1: paper row '" + name + "' is not vase, bicycle or none");
}

struct ObjectCase {
  std::string label, path;
  double scale;
  PaperRow paper;  // the paper's row this object is compared with (explicit, not guessed from the label)
};

// "LABEL|PATH|SCALE|PAPER_ROW"
ObjectCase ParseCase(const std::string& spec) {
  std::vector<std::string> f;
  std::stringstream ss(spec);
  for (std::string part; std::getline(ss, part, '|');) f.push_back(part);
  if (f.size() != 4) throw std::runtime_error("bench_table1: --case wants \"LABEL|PATH|SCALE|PAPER_ROW\", got '" + spec + "'");
  return {f[0], f[1], std::stod(f[2]), PaperRowNamed(f[3])};
}

struct Row {
  std::string object, optimizer;
  bool palm = false;  // palm candidates on (plan's default) or off (--no-palm: the paper's method)
  PaperRow paper;
  int threads = 0, grasps = 0;
  uint64_t attempts = 0;
  double wall_s = 0;
  AttemptStats st;
  size_t candidates = 0;
  double setup_s = 0;
};

Row RunCase(const PlannerContext& ctx, const std::string& label, int threads, int grasps,
            uint64_t seed) {
  Row r;
  r.object = label;
  r.optimizer = ManipOptimizerName(ctx.options().manip.optimizer);
  r.threads = threads;
  RunOptions ro;
  ro.seed = seed;
  ro.target_grasps = grasps;
  ro.threads = threads;
  ro.max_attempts = 200000;
  const RunSummary s = RunPlanner(ctx, ro);
  r.grasps = s.grasps;
  r.attempts = s.attempts;
  r.wall_s = s.wall_seconds;
  r.st = s.stats;
  return r;
}

double Div(double a, double b) { return b > 0 ? a / b : 0.0; }

}  // namespace

int main(int argc, char** argv) try {
  int grasps = 100, paper_grasps = 10;
  std::string arms_map, out = "docs/bench";
  std::vector<ObjectCase> cases;
  for (int i = 1; i < argc; i += 2) {
    const std::string k = argv[i];
    if (i + 1 >= argc) throw std::runtime_error("bench_table1: " + k + " needs a value");
    if (k == "--grasps") grasps = std::stoi(argv[i + 1]);
    else if (k == "--paper-grasps") paper_grasps = std::stoi(argv[i + 1]);
    else if (k == "--arms-map") arms_map = argv[i + 1];
    else if (k == "--out") out = argv[i + 1];
    else if (k == "--case") cases.push_back(ParseCase(argv[i + 1]));
    else throw std::runtime_error("bench_table1: unknown option '" + k + "'");
  }
  const std::string shared = BIGRASP_SHARED_DATA;
  const std::string src = BIGRASP_SOURCE_DIR;
  auto profile = std::make_shared<const RobotProfile>(RobotProfile::Load(src + "/data/robots/armar3/armar3.json"));
  std::shared_ptr<const ReachMap> map;
  const auto tm = std::chrono::steady_clock::now();
  if (!arms_map.empty()) {
    map = std::make_shared<const ReachMap>(LoadRobotReachMap(arms_map, *profile, ReachChainKind::kArms));
  } else {
    RobotReachOptions ro;
    ro.build.samples = DefaultReachSettings(ReachChainKind::kArms).samples;
    ro.build.seed = 1;
    map = std::make_shared<const ReachMap>(BuildRobotReachMap(*profile, ReachChainKind::kArms, ro));
  }
  const double map_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tm).count();
  if (cases.empty()) {
    cases = {
        {"vase (bundled)", src + "/data/objects/vase.obj", 1.0, PaperRowNamed("vase")},
        {"bicycle (bundled)", src + "/data/objects/bicycle.obj", 1.0, PaperRowNamed("bicycle")},
        {"vase_aws_collision.dae x2", shared + "/objects/vase_aws_collision.dae", 2.0, PaperRowNamed("vase")},
        {"bicycle_pybullet.stl x0.62", shared + "/objects/bicycle_pybullet.stl", 0.62, PaperRowNamed("bicycle")},
    };
  }
  std::vector<Row> rows;
  for (const ObjectCase& oc : cases) {
    // Table I reproduces the paper's method: its medial candidates only (palm off, as `plan
    // --no-palm`); plan's default adds palm candidates for parts too big for one hand (palm on).
    for (const bool palm : {false, true}) {
      ObjectSetupOptions oo;
      oo.scale = oc.scale;
      oo.palm.enabled = palm;
      oo.palm.mu = PlannerOptions{}.wrench.mu;  // as plan sets it: the run's friction
      const auto t0 = std::chrono::steady_clock::now();
      const PreparedObject obj = PrepareObject(oc.path, *profile, oo);
      for (const char* optimizer : {"nullspace", "paper"}) {
        PlannerOptions po;
        po.manip.optimizer = ParseManipOptimizer(optimizer);
        const bool paper = std::string(optimizer) == "paper";
        if (paper && palm) continue;  // the paper's Algorithm 2 with the paper's candidates only
        for (int threads : paper ? std::vector<int>{2} : std::vector<int>{1, 2}) {
          // A fresh context per run, as `plan` has: its per-candidate closings are computed on
          // first use, and a context reused from the previous run would start with them all done.
          PlannerContext ctx(profile, obj.mesh, obj.candidates, map, po);
          const double setup_s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          Row r = RunCase(ctx, oc.label, threads, paper ? paper_grasps : grasps, 1);
          r.candidates = obj.candidates.size();
          r.paper = oc.paper;
          r.setup_s = setup_s;
          r.palm = palm;
          std::fprintf(stderr, "%s %s %s %d threads: %d grasps in %.2f s\n", oc.label.c_str(),
                       palm ? "palm" : "no-palm", optimizer, threads, r.grasps, r.wall_s);
          rows.push_back(r);
        }
      }
    }
  }

  std::ostringstream md;
  md << "Harness binary: bigrasp " << Version() << " (" << GitSha() << "), " << std::thread::hardware_concurrency()
     << " hardware threads, " << CpuModel() << ". Run: --grasps " << grasps << " --paper-grasps " << paper_grasps
     << ", robot `data/robots/armar3/armar3.json`, seed 1. Arms reachability map: "
     << (arms_map.empty() ? "built in-process" : arms_map) << " (" << map_s << " s to "
     << (arms_map.empty() ? "build" : "load") << "). Paper row per object: ";
  for (size_t c = 0; c < cases.size(); ++c) md << (c ? ", " : "") << cases[c].label << " -> " << cases[c].paper.name;
  md << ".\n\n"
     << "| object | candidates | optimiser | threads | grasps | wall ms/grasp | grasps/s | thread "
        "ms/grasp | paper ms/grasp | "
        "cands/grasp (paper) | hyp/grasp (paper) | cluster ms/hyp (paper) | wrench ms/hyp (paper) "
        "| "
        "collision ms/check (paper) | close ms/hyp |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[1024];
  for (const Row& r : rows) {
    const PaperRow& p = r.paper;
    const std::string paper_ms = p.ms_per_grasp > 0 ? std::to_string(p.ms_per_grasp) : "-";
    std::snprintf(buf, sizeof(buf),
                  "| %s | %s | %s | %d | %d | %.1f | %.1f | %.1f | %s | %.1f (%s) | %.2f (%s) | "
                  "%.2f (%s) | %.2f (%s) | %.4f (%s) | %.2f |\n",
                  r.object.c_str(), r.palm ? "medial + palm (default)" : "medial (--no-palm)",
                  r.optimizer.c_str(), r.threads, r.grasps, 1e3 * Div(r.wall_s, r.grasps),
                  Div(r.grasps, r.wall_s), 1e3 * Div(r.st.t_total, r.grasps), paper_ms.c_str(),
                  Div(r.st.pairs, r.grasps), p.cands, Div(r.st.hypotheses, r.grasps), p.hyp,
                  1e3 * Div(r.st.t_cluster + r.st.t_optimize, r.st.clusters), p.cluster_ms,
                  1e3 * Div(r.st.t_wrench, r.st.hypotheses), p.wrench_ms,
                  1e3 * Div(r.st.t_collision, r.st.ik_solved), p.collision_ms,
                  1e3 * Div(r.st.t_close, r.st.hypotheses));
    md << buf;
  }
  md << "\nFunnel per object (default optimiser, 2 threads): attempts, first-candidate draws, "
        "reachable right-hand candidates after the map filter (line 3), pairs tried, IK solved, "
        "collision-free, force closure, clusters, zero-volume clusters discarded.\n\n"
     << "| object | palm | candidates | attempts | draws | reachable | pairs | IK solved | "
        "collision-free | force closure | clusters | zero volume |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    if (r.optimizer != "nullspace" || r.threads != 2) continue;
    std::snprintf(
        buf, sizeof(buf), "| %s | %s | %zu | %llu | %d | %d | %d | %d | %d | %d | %d | %d |\n",
        r.object.c_str(), r.palm ? "on" : "off", r.candidates,
        static_cast<unsigned long long>(r.attempts), r.st.first_draws, r.st.reachable, r.st.pairs,
        r.st.ik_solved, r.st.hypotheses, r.st.force_closure, r.st.clusters, r.st.zero_volume);
    md << buf;
  }
  md << "\n![Table I](table1.png)\n";
  std::cout << md.str();

  // Bar chart: valid grasps per second (log scale) per object, 1 and 2 threads, vs the paper.
  const int W = 1100, H = 520, left = 90, bottom = 430, top = 70;
  render::Image img(W, H);
  render::DrawText(&img, left, 20,
                   "valid bimanual grasps per second (log scale): paper (grey) vs bigrasp "
                   "--no-palm 1, 2 threads, paper's Algorithm 2; default (palm) 1, 2 threads",
                   Vec3(0, 0, 0), 1);
  const double lo = -1.0, hi = 3.0;  // 0.1 .. 1000 grasps/s
  auto ypix = [&](double v) { return bottom - (std::log10(std::max(v, 0.1)) - lo) / (hi - lo) * (bottom - top); };
  for (int e = -1; e <= 3; ++e) {
    const double y = ypix(std::pow(10.0, e));
    render::DrawLine(&img, left, y, W - 20, y, Vec3(0.85, 0.85, 0.85));
    render::DrawText(&img, 10, static_cast<int>(y) - 7, e < 0 ? "0.1" : std::to_string(static_cast<int>(std::pow(10, e))), Vec3(0, 0, 0), 2);
  }
  const int group_w = (W - left - 20) / static_cast<int>(cases.size());
  for (size_t c = 0; c < cases.size(); ++c) {
    const int x0 = left + static_cast<int>(c) * group_w + 10;
    std::vector<std::pair<double, Vec3>> bars;
    if (cases[c].paper.ms_per_grasp > 0) bars.push_back({1000.0 / cases[c].paper.ms_per_grasp, Vec3(0.6, 0.6, 0.6)});
    for (const Row& r : rows) {
      if (r.object != cases[c].label) continue;
      const Vec3 col = r.optimizer == "paper" ? render::CategoryColor(3)
                       : r.palm               ? render::CategoryColor(3 + r.threads)
                                              : render::CategoryColor(r.threads - 1);
      bars.push_back({Div(r.grasps, r.wall_s), col});
    }
    const int bw = (group_w - 30) / static_cast<int>(bars.size());
    for (size_t b = 0; b < bars.size(); ++b) {
      const double y = ypix(bars[b].first);
      render::FillRect(&img, x0 + static_cast<int>(b) * bw, static_cast<int>(y), bw - 4, bottom - static_cast<int>(y), bars[b].second);
    }
    render::DrawText(&img, x0, bottom + 12, cases[c].label, Vec3(0, 0, 0), 1);
  }
  render::WritePng(img, out + "/table1.png");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
