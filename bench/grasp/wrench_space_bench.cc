// Wrench space of typical bimanual contact sets, both methods (WrenchMethod): qhull's full hull
// (reference) and the expanding polytope (default). 8 cone edges, mu 0.5, compute_volume = false
// (force closure + epsilon only, as per planner hypothesis), plus the volume pass separately.
// Paper (IV-C): 22 ms per grasp. Run: build/bench/bench_wrench_space [--markdown] [benchmark flags]
// (docs/bench/grasp.md). --markdown: the usual console table goes to stderr, and a markdown table of
// all rows (qhull and expanding polytope side by side, speed-up) to stdout at the end.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "core/rng.h"
#include "grasp/wrench_space.h"

namespace bigrasp {
namespace {

// N random contacts on a 0.1 m blob, normals tilted radial (the original benchmark sets).
std::vector<std::vector<Contact>> MakeBlobSets(int contacts, int sets) {
  std::vector<std::vector<Contact>> out;
  for (int s = 0; s < sets; ++s) {
    Rng rng = Rng::ForStream(17, s);
    std::vector<Contact> set;
    for (int i = 0; i < contacts; ++i) {
      Contact k;
      const Vec3 d = rng.UnitVector();
      k.p_O = 0.1 * rng.Uniform(0.6, 1.0) * d;
      k.n_O = (d + 0.3 * rng.UnitVector()).normalized();
      k.hand = i < contacts / 2 ? 0 : 1;
      set.push_back(k);
    }
    out.push_back(set);
  }
  return out;
}

// Two hands: contacts/2 contacts each, clustered on two roughly opposite sides of the object
// (each hand's fingers touch one region), as the planner's hypotheses after closing both hands.
std::vector<std::vector<Contact>> MakeTwoHandSets(int contacts, int sets) {
  std::vector<std::vector<Contact>> out;
  for (int s = 0; s < sets; ++s) {
    Rng rng = Rng::ForStream(23, s);
    std::vector<Contact> set;
    const Vec3 side = rng.UnitVector();
    const Vec3 other = Vec3(-side + 0.6 * rng.UnitVector()).normalized();
    for (int i = 0; i < contacts; ++i) {
      Contact k;
      k.hand = i < contacts / 2 ? 0 : 1;
      const Vec3 d = ((k.hand == 0 ? side : other) + 0.5 * rng.UnitVector()).normalized();
      k.p_O = 0.1 * rng.Uniform(0.7, 1.0) * d;
      k.n_O = (d + 0.3 * rng.UnitVector()).normalized();
      set.push_back(k);
    }
    out.push_back(set);
  }
  return out;
}

// Contacts on one hemisphere of the blob (n.z >= 0.5 for all): a hand that touches only one side;
// never force closure. Measures how fast a failing hypothesis is rejected.
std::vector<std::vector<Contact>> MakeOneSidedSets(int contacts, int sets) {
  std::vector<std::vector<Contact>> out;
  for (int s = 0; s < sets; ++s) {
    Rng rng = Rng::ForStream(29, s);
    std::vector<Contact> set;
    while (static_cast<int>(set.size()) < contacts) {
      Contact k;
      const Vec3 d = rng.UnitVector();
      k.p_O = 0.1 * rng.Uniform(0.6, 1.0) * d;
      k.n_O = (d + 0.3 * rng.UnitVector()).normalized();
      if (k.n_O.z() < 0.5) continue;  // every cone edge (half-angle 26.6 deg) then pushes down
      k.hand = static_cast<int>(set.size()) < contacts / 2 ? 0 : 1;
      set.push_back(k);
    }
    out.push_back(set);
  }
  return out;
}

// range(0): contacts; range(1): 0 = expanding polytope, 1 = qhull; range(2): 0 = blob, 1 = two
// hands, 2 = one-sided (no force closure); range(3): 1 = compute_volume.
void BM_GraspWrenchSpace(benchmark::State& state) {
  const int contacts = static_cast<int>(state.range(0));
  const bool qhull = state.range(1) == 1;
  const int kind = static_cast<int>(state.range(2));
  const auto sets = kind == 0   ? MakeBlobSets(contacts, 64)
                    : kind == 1 ? MakeTwoHandSets(contacts, 64)
                                : MakeOneSidedSets(contacts, 64);
  WrenchSpaceWorkspace ws;
  WrenchSpaceOptions options;
  options.method = qhull ? WrenchMethod::kQhull : WrenchMethod::kExpandingPolytope;
  options.compute_volume = state.range(3) == 1;
  size_t i = 0;
  int closures = 0;
  double facets = 0, vertices = 0;
  for (auto _ : state) {
    const WrenchSpaceResult r = EvaluateGraspWrenchSpace(sets[i % sets.size()], Vec3::Zero(), 0.1, options, &ws);
    closures += r.force_closure;
    facets += r.num_facets;
    vertices += r.num_vertices;
    benchmark::DoNotOptimize(r.epsilon);
    ++i;
  }
  state.SetLabel(std::string(qhull ? "qhull" : "expanding_polytope") + (kind == 0 ? " blob" : kind == 1 ? " two_hands" : " one_sided") +
                 (options.compute_volume ? " +volume" : ""));
  state.counters["points"] = contacts * options.cone_edges;
  state.counters["facets"] = facets / static_cast<double>(i);
  state.counters["vertices"] = vertices / static_cast<double>(i);
  state.counters["fc_frac"] = closures / static_cast<double>(i);
  state.counters["fallbacks"] = static_cast<double>(ws.fallback_count());
}
BENCHMARK(BM_GraspWrenchSpace)
    ->ArgsProduct({{6, 10, 12, 16}, {0, 1}, {0}, {0}})
    ->ArgsProduct({{10, 16, 20}, {0, 1}, {1}, {0}})
    ->ArgsProduct({{10, 16}, {0, 1}, {2}, {0}})
    ->Args({16, 0, 1, 1})
    ->Unit(benchmark::kMicrosecond);

// Console output to stderr; collects the runs and prints them as one markdown table.
class MarkdownReporter : public benchmark::ConsoleReporter {
 public:
  MarkdownReporter() : ConsoleReporter(OO_Tabular) {  // no colour codes in the log
    SetOutputStream(&std::cerr);
    SetErrorStream(&std::cerr);
  }
  void ReportRuns(const std::vector<Run>& reports) override {
    ConsoleReporter::ReportRuns(reports);
    for (const Run& run : reports) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      int contacts = 0, qhull = 0, kind = 0, volume = 0;
      if (std::sscanf(run.run_name.args.c_str(), "%d/%d/%d/%d", &contacts, &qhull, &kind, &volume) != 4) continue;
      Row& row = rows_[std::make_tuple(volume, kind, contacts)];
      Method& m = qhull ? row.qhull : row.epa;
      m.present = true;
      m.cpu_us = run.GetAdjustedCPUTime() * Microseconds(run.time_unit);
      m.wall_us = run.GetAdjustedRealTime() * Microseconds(run.time_unit);
      m.facets = Counter(run, "facets");
      m.vertices = Counter(run, "vertices");
      m.fc = Counter(run, "fc_frac");
      m.fallbacks = Counter(run, "fallbacks");
      m.points = Counter(run, "points");
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("| sets | contacts | points | volume | qhull CPU | qhull facets | expanding polytope CPU | "
                "wall | facets | vertices | fallbacks | speed-up | force closure |\n");
    std::printf("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const auto& [key, row] : rows_) {
      const auto [volume, kind, contacts] = key;
      const Method& q = row.qhull;
      const Method& e = row.epa;
      const Method& any = e.present ? e : q;
      std::printf("| %s | %d | %.0f | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.0f %% |\n",
                  kind == 0 ? "blob" : kind == 1 ? "two hands" : "one-sided", contacts, any.points,
                  volume ? "yes" : "no", q.present ? Time(q.cpu_us).c_str() : "-",
                  q.present ? Count(q.facets).c_str() : "-", e.present ? Time(e.cpu_us).c_str() : "-",
                  e.present ? Time(e.wall_us).c_str() : "-", e.present ? Count(e.facets).c_str() : "-",
                  e.present ? Fixed(e.vertices, 1).c_str() : "-", e.present ? Fixed(e.fallbacks, 0).c_str() : "-",
                  q.present && e.present ? (Fixed(q.cpu_us / e.cpu_us, 0) + "x").c_str() : "-", 100.0 * any.fc);
    }
  }

 private:
  struct Method {
    bool present = false;
    double cpu_us = 0, wall_us = 0, facets = 0, vertices = 0, fc = 0, fallbacks = 0, points = 0;
  };
  struct Row {
    Method qhull, epa;
  };
  static double Microseconds(benchmark::TimeUnit unit) {
    switch (unit) {
      case benchmark::kNanosecond: return 1e-3;
      case benchmark::kMicrosecond: return 1.0;
      case benchmark::kMillisecond: return 1e3;
      case benchmark::kSecond: return 1e6;
    }
    return 1.0;
  }
  static double Counter(const Run& run, const char* name) {
    const auto it = run.counters.find(name);
    return it == run.counters.end() ? 0.0 : it->second.value;
  }
  static std::string Fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
    return buf;
  }
  static std::string Time(double us) {
    char buf[64];
    if (us >= 1000)
      std::snprintf(buf, sizeof(buf), "%.3g ms", us / 1000);
    else
      std::snprintf(buf, sizeof(buf), "%.3g us", us);
    return buf;
  }
  static std::string Count(double n) {
    char buf[64];
    if (n >= 1000)
      std::snprintf(buf, sizeof(buf), "%.3gk", n / 1000);
    else
      std::snprintf(buf, sizeof(buf), "%.0f", n);
    return buf;
  }
  // (compute_volume, kind, contacts) -> both methods; std::map orders the table.
  std::map<std::tuple<int, int, int>, Row> rows_;
};

}  // namespace
}  // namespace bigrasp

int main(int argc, char** argv) {
  bool markdown = false;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--markdown") == 0)
      markdown = true;
    else
      argv[out++] = argv[i];
  }
  argc = out;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (markdown) {
    bigrasp::MarkdownReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
  } else {
    benchmark::RunSpecifiedBenchmarks();
  }
  benchmark::Shutdown();
  return 0;
}
