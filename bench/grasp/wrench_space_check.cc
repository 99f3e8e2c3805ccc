// Robustness and accuracy runs of the expanding polytope (grasp/wrench_epa.h) on many random contact
// sets, beyond what the unit test (tests/grasp/wrench_epa_test.cc, 1010 sets) can afford. Prints
// markdown (docs/bench/grasp.md, docs/wrench_space.md).
//
//   bench_wrench_check --robustness N [--seed S]  N sets (N/4 per kind), expanding polytope only:
//       fallbacks to qhull of EvaluateWrenchHull (WrenchSpaceWorkspace::fallback_count()) and, for the
//       raw algorithm (ComputeEpsilonExpandingPolytope without the flatness pre-check), kFailed / kFlat
//       outcomes and the new facets whose plane needed the QR (EpaWorkspace::qr_planes).
//   bench_wrench_check --vs-qhull N [--seed S]    N sets (N/4 per kind) compared with the full qhull
//       hull exactly as the unit test does: verdict mismatches, epsilon outside the test's tolerance,
//       worst |epsilon difference|, fallbacks.
//   bench_wrench_check --vs-qhull test            the unit test's own 1010 sets (280/280/250/200).
//   bench_wrench_check --lattice N [--seed S]     N box sets whose contacts lie on a 2.5 cm grid, 30 %
//       of them duplicated (many exactly coplanar and repeated cones), compared with qhull.
//
// Set kinds and their generator are the unit test's (tests/grasp/random_contact_sets.h: sphere, box, near-degenerate,
// two hands; mu 0.2-1; 8 cone edges with probability 0.7, else 4 or 6). Set `trial` of kind k uses
// Rng::ForStream(4242 + k + 8 S, trial): seed 0 gives the unit test's sets (its first 280/280/250/200
// trials), any other seed other sets.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/rng.h"
#include "grasp/wrench_epa.h"
#include "grasp/wrench_space.h"
#include "tests/grasp/random_contact_sets.h"

namespace bigrasp {
namespace {

// The unit test's agreement criterion (tests/grasp/random_contact_sets.h).
using testing::kAbsTol;
using testing::kBoundaryBand;
using testing::kRelTol;
using testing::KindName;
using testing::MakeSet;
using testing::RandomSet;
using testing::SetKind;

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

struct KindStats {
  int sets = 0, min_contacts = 1 << 30, max_contacts = 0;
  int closures = 0, fallbacks = 0, raw_failed = 0, raw_flat = 0, sets_with_qr = 0;
  long long facets = 0, qr_planes = 0;
  // --vs-qhull
  int compared = 0, boundary = 0, verdict_mismatch = 0, outside_tol = 0, raw_mismatch = 0;
  double worst_abs = 0.0, worst_rel = 0.0, worst_raw_abs = 0.0;
  double seconds = 0.0;
};

void CountSet(const RandomSet& set, KindStats* s) {
  ++s->sets;
  s->min_contacts = std::min(s->min_contacts, static_cast<int>(set.contacts.size()));
  s->max_contacts = std::max(s->max_contacts, static_cast<int>(set.contacts.size()));
}

// Expanding polytope only: EvaluateWrenchHull (pre-check + fallback) and the raw algorithm.
KindStats Robustness(SetKind kind, int sets, uint64_t seed) {
  KindStats s;
  WrenchSpaceWorkspace ws;
  EpaWorkspace epa;
  std::vector<Vec6> w;
  const auto start = std::chrono::steady_clock::now();
  for (int trial = 0; trial < sets; ++trial) {
    const RandomSet set = MakeSet(kind, seed, trial);
    CountSet(set, &s);
    w.clear();
    BuildContactWrenches(set.contacts, Vec3::Zero(), set.rho, set.options, &w);
    WrenchSpaceOptions fast = set.options;
    fast.compute_volume = false;
    const WrenchSpaceResult f = EvaluateWrenchHull(w, fast, &ws);
    s.closures += f.force_closure;
    const long long qr_before = epa.qr_planes;
    const EpaResult e = ComputeEpsilonExpandingPolytope(w.data(), static_cast<int>(w.size()), kForceClosureMargin, &epa);
    s.raw_failed += e.status == EpaStatus::kFailed;
    s.raw_flat += e.status == EpaStatus::kFlat;
    s.facets += e.facets_created;
    s.sets_with_qr += epa.qr_planes > qr_before;
  }
  s.fallbacks = static_cast<int>(ws.fallback_count());
  s.qr_planes = epa.qr_planes;
  s.seconds = Seconds(start);
  return s;
}

// The unit test's comparison (AgreesWithQhullOnRandomContactSets), counting instead of asserting.
KindStats VsQhull(SetKind kind, int sets, uint64_t seed) {
  KindStats s;
  WrenchSpaceWorkspace ws;
  EpaWorkspace epa;
  std::vector<Vec6> w;
  const auto start = std::chrono::steady_clock::now();
  for (int trial = 0; trial < sets; ++trial) {
    const RandomSet set = MakeSet(kind, seed, trial);
    CountSet(set, &s);
    w.clear();
    BuildContactWrenches(set.contacts, Vec3::Zero(), set.rho, set.options, &w);
    WrenchSpaceOptions reference = set.options;
    reference.method = WrenchMethod::kQhull;
    reference.compute_volume = false;
    const WrenchSpaceResult q = EvaluateWrenchHull(w, reference, &ws);
    WrenchSpaceOptions fast = set.options;
    fast.compute_volume = false;
    const WrenchSpaceResult f = EvaluateWrenchHull(w, fast, &ws);
    const long long qr_before = epa.qr_planes;
    const EpaResult e = ComputeEpsilonExpandingPolytope(w.data(), static_cast<int>(w.size()), kForceClosureMargin, &epa);
    s.raw_failed += e.status == EpaStatus::kFailed;
    s.raw_flat += e.status == EpaStatus::kFlat;
    s.sets_with_qr += epa.qr_planes > qr_before;
    if (q.force_closure && q.epsilon < kBoundaryBand) {
      ++s.boundary;
      continue;
    }
    ++s.compared;
    s.closures += q.force_closure;
    const double tol = std::max(kAbsTol, kRelTol * q.epsilon);
    const double diff = std::abs(f.epsilon - q.epsilon);
    s.verdict_mismatch += f.force_closure != q.force_closure;
    s.outside_tol += diff > tol;
    s.worst_abs = std::max(s.worst_abs, diff);
    if (q.epsilon > 0) s.worst_rel = std::max(s.worst_rel, diff / q.epsilon);
    if (e.status == EpaStatus::kForceClosure || e.status == EpaStatus::kNotForceClosure) {
      s.raw_mismatch += (e.status == EpaStatus::kForceClosure) != q.force_closure;
      s.worst_raw_abs = std::max(s.worst_raw_abs, std::abs(e.epsilon - q.epsilon));
    }
  }
  s.fallbacks = static_cast<int>(ws.fallback_count());
  s.qr_planes = epa.qr_planes;
  s.seconds = Seconds(start);
  return s;
}

void PrintRobustness(const std::vector<SetKind>& kinds, const std::vector<KindStats>& rows) {
  std::printf("| sets | count | contacts | force closure | fallbacks to qhull | raw: kFailed | raw: kFlat | "
              "raw: facets created per set | raw: QR planes | sets with a QR plane | time |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  KindStats t;
  for (size_t k = 0; k < rows.size(); ++k) {
    const KindStats& s = rows[k];
    std::printf("| %s | %d | %d-%d | %.1f %% | %d | %d | %d | %.0f | %lld | %d | %.1f s |\n", KindName(kinds[k]), s.sets,
                s.min_contacts, s.max_contacts, 100.0 * s.closures / std::max(1, s.sets), s.fallbacks, s.raw_failed,
                s.raw_flat, static_cast<double>(s.facets) / std::max(1, s.sets), s.qr_planes, s.sets_with_qr, s.seconds);
    t.sets += s.sets, t.closures += s.closures, t.fallbacks += s.fallbacks, t.raw_failed += s.raw_failed;
    t.raw_flat += s.raw_flat, t.facets += s.facets, t.qr_planes += s.qr_planes, t.sets_with_qr += s.sets_with_qr;
    t.min_contacts = std::min(t.min_contacts, s.min_contacts), t.max_contacts = std::max(t.max_contacts, s.max_contacts);
    t.seconds += s.seconds;
  }
  std::printf("| **all** | %d | %d-%d | %.1f %% | **%d** | %d | %d | %.0f | **%lld** | %d | %.1f s |\n", t.sets,
              t.min_contacts, t.max_contacts, 100.0 * t.closures / std::max(1, t.sets), t.fallbacks, t.raw_failed,
              t.raw_flat, static_cast<double>(t.facets) / std::max(1, t.sets), t.qr_planes, t.sets_with_qr, t.seconds);
}

void PrintVsQhull(const std::vector<SetKind>& kinds, const std::vector<KindStats>& rows) {
  std::printf("| sets | count | contacts | compared | skipped (qhull: force closure, epsilon < 1e-8) | force closure | "
              "verdict mismatches | epsilon outside max(1e-9, 1e-7 eps) | worst abs. epsilon difference | "
              "worst rel. difference | raw: verdict mismatches | raw: worst abs. difference | fallbacks to qhull | "
              "raw: kFailed | time |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  KindStats t;
  for (size_t k = 0; k < rows.size(); ++k) {
    const KindStats& s = rows[k];
    std::printf("| %s | %d | %d-%d | %d | %d | %.1f %% | %d | %d | %.2g | %.2g | %d | %.2g | %d | %d | %.1f s |\n",
                KindName(kinds[k]), s.sets, s.min_contacts, s.max_contacts, s.compared, s.boundary,
                100.0 * s.closures / std::max(1, s.compared), s.verdict_mismatch, s.outside_tol, s.worst_abs, s.worst_rel,
                s.raw_mismatch, s.worst_raw_abs, s.fallbacks, s.raw_failed, s.seconds);
    t.sets += s.sets, t.compared += s.compared, t.boundary += s.boundary, t.closures += s.closures;
    t.verdict_mismatch += s.verdict_mismatch, t.outside_tol += s.outside_tol, t.raw_mismatch += s.raw_mismatch;
    t.worst_abs = std::max(t.worst_abs, s.worst_abs), t.worst_rel = std::max(t.worst_rel, s.worst_rel);
    t.worst_raw_abs = std::max(t.worst_raw_abs, s.worst_raw_abs), t.fallbacks += s.fallbacks;
    t.raw_failed += s.raw_failed, t.seconds += s.seconds;
    t.min_contacts = std::min(t.min_contacts, s.min_contacts), t.max_contacts = std::max(t.max_contacts, s.max_contacts);
  }
  if (rows.size() > 1)
    std::printf("| **all** | %d | %d-%d | %d | %d | %.1f %% | **%d** | %d | **%.2g** | %.2g | %d | %.2g | %d | %d | %.1f s |\n",
                t.sets, t.min_contacts, t.max_contacts, t.compared, t.boundary,
                100.0 * t.closures / std::max(1, t.compared), t.verdict_mismatch, t.outside_tol, t.worst_abs,
                t.worst_rel, t.raw_mismatch, t.worst_raw_abs, t.fallbacks, t.raw_failed, t.seconds);
}

int Usage() {
  std::fprintf(stderr,
               "usage: bench_wrench_check --robustness N [--seed S]\n"
               "       bench_wrench_check --vs-qhull N|test [--seed S]\n"
               "       bench_wrench_check --lattice N [--seed S]\n"
               "N sets (N/4 per kind for --robustness / --vs-qhull); --seed 0 = the unit test's sets.\n");
  return 2;
}

}  // namespace
}  // namespace bigrasp

int main(int argc, char** argv) {
  using namespace bigrasp;
  std::string mode, count_arg;
  uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--robustness" || a == "--vs-qhull" || a == "--lattice") && i + 1 < argc) {
      mode = a;
      count_arg = argv[++i];
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      return Usage();
    }
  }
  if (mode.empty()) return Usage();
  const std::vector<SetKind> four = {SetKind::kSphere, SetKind::kBox, SetKind::kDegenerate, SetKind::kTwoHands};
  std::vector<int> per_kind;
  if (mode == "--vs-qhull" && count_arg == "test") {
    per_kind = {280, 280, 250, 200};  // tests/grasp/wrench_epa_test.cc
    seed = 0;
  } else {
    const int n = std::atoi(count_arg.c_str());
    if (n <= 0) return Usage();
    if (mode == "--lattice")
      per_kind = {n};
    else
      per_kind.assign(4, n / 4);
  }
  const std::vector<SetKind> kinds = mode == "--lattice" ? std::vector<SetKind>{SetKind::kLattice} : four;
  std::vector<KindStats> rows;
  for (size_t k = 0; k < kinds.size(); ++k)
    rows.push_back(mode == "--robustness" ? Robustness(kinds[k], per_kind[k], seed) : VsQhull(kinds[k], per_kind[k], seed));
  int total = 0;
  for (int n : per_kind) total += n;
  std::printf("`bench_wrench_check %s %s", mode.c_str(), count_arg.c_str());
  if (count_arg != "test") std::printf(" --seed %llu", static_cast<unsigned long long>(seed));
  std::printf("`: %d sets, seed %llu%s.\n\n", total, static_cast<unsigned long long>(seed),
              seed == 0 ? " (the unit test's sets)" : "");
  if (mode == "--robustness")
    PrintRobustness(kinds, rows);
  else
    PrintVsQhull(kinds, rows);
  return 0;
}
