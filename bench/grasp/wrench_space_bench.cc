// Wrench space of typical bimanual contact sets, both methods (WrenchMethod): qhull's full hull
// (reference) and the expanding polytope (default). 8 cone edges, mu 0.5, compute_volume = false
// (force closure + epsilon only, as per planner hypothesis), plus the volume pass separately.
// Paper (IV-C): 22 ms per grasp. Run: build/bench/bench_wrench_space (docs/bench/grasp.md).
#include <benchmark/benchmark.h>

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

}  // namespace
}  // namespace bigrasp

BENCHMARK_MAIN();
