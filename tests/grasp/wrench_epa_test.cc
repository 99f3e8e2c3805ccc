// The expanding-polytope epsilon (grasp/wrench_epa.h) against the full qhull hull (the reference
// method of grasp/wrench_space.h) on random contact sets of many kinds.
#include "grasp/wrench_epa.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "grasp/wrench_space.h"
#include "grasp/random_contact_sets.h"
#include "kinematics/alloc_counter.h"

namespace bigrasp {
namespace {

using testing::kAbsTol;
using testing::kBoundaryBand;
using testing::kRelTol;

using testing::KindName;
using testing::MakeContact;
using testing::RandomSet;
using testing::SetKind;

// The unit test's sets are seed 0 of the shared generator.
RandomSet MakeSet(SetKind kind, int trial) { return testing::MakeSet(kind, 0, trial); }

TEST(WrenchEpaTest, AgreesWithQhullOnRandomContactSets) {
  WrenchSpaceWorkspace ws;
  EpaWorkspace epa_ws;
  const SetKind kinds[] = {SetKind::kSphere, SetKind::kBox, SetKind::kDegenerate, SetKind::kTwoHands};
  const int per_kind[] = {280, 280, 250, 200};
  int compared = 0, closures = 0, boundary = 0, failed = 0, flat_mismatch = 0;
  double worst_abs = 0.0;
  for (int k = 0; k < 4; ++k) {
    int kind_closures = 0;
    for (int trial = 0; trial < per_kind[k]; ++trial) {
      const RandomSet set = MakeSet(kinds[k], trial);
      std::vector<Vec6> w;
      BuildContactWrenches(set.contacts, Vec3::Zero(), set.rho, set.options, &w);
      WrenchSpaceOptions reference = set.options;
      reference.method = WrenchMethod::kQhull;
      reference.compute_volume = false;
      const WrenchSpaceResult q = EvaluateWrenchHull(w, reference, &ws);
      WrenchSpaceOptions fast = set.options;
      fast.compute_volume = false;
      const WrenchSpaceResult f = EvaluateWrenchHull(w, fast, &ws);
      // The raw algorithm, without the eigenvalue pre-check and the qhull fallback.
      const EpaResult e =
          ComputeEpsilonExpandingPolytope(w.data(), static_cast<int>(w.size()), kForceClosureMargin, &epa_ws);
      const std::string where = std::string(KindName(kinds[k])) + " trial " + std::to_string(trial) + ", " +
                                std::to_string(set.contacts.size()) + " contacts";
      if (e.status == EpaStatus::kFailed) ++failed;
      if (q.force_closure && q.epsilon < kBoundaryBand) {
        ++boundary;
        continue;
      }
      ++compared;
      kind_closures += q.force_closure;
      ASSERT_EQ(f.force_closure, q.force_closure) << where << ": qhull epsilon " << q.epsilon;
      EXPECT_NEAR(f.epsilon, q.epsilon, std::max(kAbsTol, kRelTol * q.epsilon)) << where;
      worst_abs = std::max(worst_abs, std::abs(f.epsilon - q.epsilon));
      if (e.status == EpaStatus::kForceClosure || e.status == EpaStatus::kNotForceClosure) {
        EXPECT_EQ(e.status == EpaStatus::kForceClosure, q.force_closure) << where;
        EXPECT_NEAR(e.epsilon, q.epsilon, std::max(kAbsTol, kRelTol * q.epsilon)) << where;
        if (q.force_closure) {
          EXPECT_LE(e.facets_created, std::max(q.num_facets * 4, 2000)) << where;
        }
      } else if (e.status == EpaStatus::kFlat) {
        // Only sets that the eigenvalue pre-check also calls flat, or that are not force closure.
        flat_mismatch += q.force_closure;
      }
    }
    closures += kind_closures;
    if (kinds[k] != SetKind::kDegenerate) {
      EXPECT_GT(kind_closures, per_kind[k] / 10) << KindName(kinds[k]);
    }
  }
  EXPECT_GE(compared, 1000);
  EXPECT_LE(boundary, 10);
  EXPECT_EQ(flat_mismatch, 0);
  // Fallbacks to qhull must stay rare (they cost the full hull).
  EXPECT_LE(failed, compared / 100) << failed << " kFailed of " << compared;
  EXPECT_LE(ws.fallback_count(), failed);  // the pre-check removes flat sets first
  RecordProperty("compared", compared);
  RecordProperty("closures", closures);
  RecordProperty("boundary_skipped", boundary);
  RecordProperty("fallbacks", failed);
  char worst[32];
  std::snprintf(worst, sizeof(worst), "%.3g", worst_abs);
  RecordProperty("worst_abs_difference", worst);
}

TEST(WrenchEpaTest, EpsilonAndVerdictDoNotDependOnComputeVolume) {
  // The planner evaluates candidates without the volume and re-evaluates kept grasps with it: both
  // calls must agree; the volume is the qhull volume in either method.
  WrenchSpaceWorkspace ws;
  for (int trial = 0; trial < 20; ++trial) {
    const RandomSet set = MakeSet(SetKind::kTwoHands, 1000 + trial);
    WrenchSpaceOptions fast = set.options;
    fast.compute_volume = false;
    WrenchSpaceOptions with_volume = set.options;
    WrenchSpaceOptions reference = set.options;
    reference.method = WrenchMethod::kQhull;
    const WrenchSpaceResult a = EvaluateGraspWrenchSpace(set.contacts, Vec3::Zero(), set.rho, fast, &ws);
    const WrenchSpaceResult b = EvaluateGraspWrenchSpace(set.contacts, Vec3::Zero(), set.rho, with_volume, &ws);
    const WrenchSpaceResult q = EvaluateGraspWrenchSpace(set.contacts, Vec3::Zero(), set.rho, reference, &ws);
    EXPECT_EQ(a.force_closure, b.force_closure);
    EXPECT_EQ(a.epsilon, b.epsilon);
    EXPECT_EQ(a.num_facets, b.num_facets);
    EXPECT_EQ(a.volume, 0.0);
    EXPECT_GT(b.volume, 0.0);
    EXPECT_EQ(b.volume, q.volume);
    EXPECT_NEAR(b.epsilon, q.epsilon, kAbsTol);
  }
}

TEST(WrenchEpaTest, FacetCapFallsBackToQhull) {
  // The fallback path (taken on any internal inconsistency; 0 fallbacks in 100,000 random sets of this
  // file's generator: `build/bench/bench_wrench_check --robustness 100000 --seed 1`,
  // bench/grasp/wrench_space_check.cc, docs/wrench_space.md)
  // exercised through the facet cap: the result must then be qhull's, flagged and counted.
  WrenchSpaceWorkspace ws;
  int fallbacks = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const RandomSet set = MakeSet(SetKind::kSphere, 3000 + trial);
    WrenchSpaceOptions capped = set.options;
    capped.compute_volume = false;
    capped.max_polytope_facets = 20;
    WrenchSpaceOptions reference = capped;
    reference.method = WrenchMethod::kQhull;
    const WrenchSpaceResult c = EvaluateGraspWrenchSpace(set.contacts, Vec3::Zero(), set.rho, capped, &ws);
    const WrenchSpaceResult q = EvaluateGraspWrenchSpace(set.contacts, Vec3::Zero(), set.rho, reference, &ws);
    fallbacks += c.qhull_fallback;
    if (c.qhull_fallback) {
      EXPECT_EQ(c.force_closure, q.force_closure);
      EXPECT_EQ(c.epsilon, q.epsilon);
      EXPECT_EQ(c.num_facets, q.num_facets);
      EXPECT_EQ(c.num_vertices, 0);
    }
  }
  EXPECT_GT(fallbacks, 0);
  EXPECT_EQ(ws.fallback_count(), fallbacks);
  EXPECT_LE(ws.expanding_polytope_count(), 5);  // flat sets stop at the pre-check
  EXPECT_GE(ws.expanding_polytope_count(), fallbacks);
}

TEST(WrenchEpaTest, WarmWorkspaceDoesNotAllocate) {
  std::vector<RandomSet> sets;
  for (int trial = 0; trial < 20; ++trial) sets.push_back(MakeSet(SetKind::kTwoHands, 2000 + trial));
  WrenchSpaceWorkspace ws;
  std::vector<WrenchSpaceResult> first;
  for (const RandomSet& set : sets) {  // warm-up: the workspace grows to the largest set
    WrenchSpaceOptions options = set.options;
    options.compute_volume = false;
    first.push_back(EvaluateGraspWrenchSpace(set.contacts, Vec3::Zero(), set.rho, options, &ws));
  }
  std::vector<WrenchSpaceResult> second(sets.size());
  ::bigrasp::testing::StartCountingAllocations();
  for (size_t i = 0; i < sets.size(); ++i) {
    WrenchSpaceOptions options = sets[i].options;
    options.compute_volume = false;
    second[i] = EvaluateGraspWrenchSpace(sets[i].contacts, Vec3::Zero(), sets[i].rho, options, &ws);
  }
  ::bigrasp::testing::StopCountingAllocations();
  if (::bigrasp::testing::AllocationCountingAvailable()) {
    EXPECT_EQ(::bigrasp::testing::AllocationCount(), 0u);
  }
  for (size_t i = 0; i < sets.size(); ++i) {  // and the reused workspace gives identical results
    EXPECT_EQ(second[i].epsilon, first[i].epsilon);
    EXPECT_EQ(second[i].num_facets, first[i].num_facets);
  }
}

TEST(WrenchEpaTest, DegeneratePointSetsDoNotCrash) {
  EpaWorkspace ws;
  // Too few points, all identical, all zero, a 5D subspace: flat.
  std::vector<Vec6> w(6, Vec6::Constant(0.2));
  EXPECT_EQ(ComputeEpsilonExpandingPolytope(w.data(), 6, kForceClosureMargin, &ws).status, EpaStatus::kFlat);
  w.assign(30, Vec6::Constant(0.2));
  EXPECT_EQ(ComputeEpsilonExpandingPolytope(w.data(), 30, kForceClosureMargin, &ws).status, EpaStatus::kFlat);
  w.assign(30, Vec6::Zero());
  EXPECT_EQ(ComputeEpsilonExpandingPolytope(w.data(), 30, kForceClosureMargin, &ws).status, EpaStatus::kFlat);
  Rng rng(5);
  for (Vec6& x : w) {
    for (int k = 0; k < 5; ++k) x[k] = rng.Uniform(-1, 1);
    x[5] = 0.0;
  }
  EXPECT_EQ(ComputeEpsilonExpandingPolytope(w.data(), 30, kForceClosureMargin, &ws).status, EpaStatus::kFlat);
  // The origin exactly on a facet (the cube [0, 1] x [-1, 1]^5): not force closure, epsilon 0.
  std::vector<Vec6> cube;
  for (int m = 0; m < 64; ++m) {
    Vec6 x;
    for (int k = 0; k < 6; ++k) x[k] = (m >> k) & 1 ? 1.0 : -1.0;
    x[0] = x[0] > 0 ? 1.0 : 0.0;
    cube.push_back(x);
  }
  const EpaResult on_face = ComputeEpsilonExpandingPolytope(cube.data(), 64, kForceClosureMargin, &ws);
  EXPECT_EQ(on_face.status, EpaStatus::kNotForceClosure);
  EXPECT_EQ(on_face.epsilon, 0.0);
  // Shifted by 2 * margin into the cube: force closure with epsilon 2 * margin.
  for (Vec6& x : cube) x[0] -= 2 * kForceClosureMargin;
  const EpaResult inside = ComputeEpsilonExpandingPolytope(cube.data(), 64, kForceClosureMargin, &ws);
  EXPECT_EQ(inside.status, EpaStatus::kForceClosure);
  EXPECT_NEAR(inside.epsilon, 2 * kForceClosureMargin, 1e-15);
  // A NaN or infinity: kFailed (the caller's qhull fallback rejects it too), never a hang or crash.
  cube[9][1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ComputeEpsilonExpandingPolytope(cube.data(), 64, kForceClosureMargin, &ws).status, EpaStatus::kFailed);
  cube[9][1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ComputeEpsilonExpandingPolytope(cube.data(), 64, kForceClosureMargin, &ws).status, EpaStatus::kFailed);
}

}  // namespace
}  // namespace bigrasp
