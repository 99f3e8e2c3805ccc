// Wrench space of typical bimanual contact sets: 10-16 contacts on a 0.1 m blob, 8 cone edges
// (80-128 6D points). Paper (IV-C): 22 ms per grasp. Run: build/bench/bench_wrench_space
#include <benchmark/benchmark.h>

#include "core/rng.h"
#include "grasp/wrench_space.h"

namespace bigrasp {
namespace {

std::vector<std::vector<Contact>> MakeSets(int contacts, int sets) {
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

void BM_GraspWrenchSpace(benchmark::State& state) {
  const int contacts = static_cast<int>(state.range(0));
  const auto sets = MakeSets(contacts, 64);
  WrenchSpaceWorkspace ws;
  WrenchSpaceOptions options;
  size_t i = 0;
  int closures = 0;
  double facets = 0;
  for (auto _ : state) {
    const WrenchSpaceResult r = EvaluateGraspWrenchSpace(sets[i % sets.size()], Vec3::Zero(), 0.1, options, &ws);
    closures += r.force_closure;
    facets += r.num_facets;
    benchmark::DoNotOptimize(r.epsilon);
    ++i;
  }
  state.counters["points"] = contacts * options.cone_edges;
  state.counters["facets"] = facets / static_cast<double>(i);
  state.counters["fc_frac"] = closures / static_cast<double>(i);
}
BENCHMARK(BM_GraspWrenchSpace)->Arg(6)->Arg(10)->Arg(12)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bigrasp

BENCHMARK_MAIN();
