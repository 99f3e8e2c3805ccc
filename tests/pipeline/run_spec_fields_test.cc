// Every field of a RunSpec is part of the run's identity or listed here as deliberately left out
// (issue 26: CanonicalParams missed IkOptions::max_attempts, and a hand list of edits could not
// notice a field left out). Each options struct's fields are counted by aggregate initialisation
// (the number of initialisers T{...} accepts) and compared with the keys its canonical
// serialisation (pipeline::canonical) writes plus its named exclusions: adding a field to any of
// these structs without a canonical key (or an exclusion with its reason) fails this test.
#include <gtest/gtest.h>

#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "pipeline/run_spec.h"

namespace bigrasp::pipeline {
namespace {

// ---- field count of an aggregate ---------------------------------------------------------------
struct AnyField {
  template <class U, class = std::enable_if_t<!std::is_lvalue_reference_v<U>>>
  operator U() const;  // unevaluated only
};
template <class T, class Seq, class = void>
struct Initialisable : std::false_type {};
template <class T, size_t... I>
struct Initialisable<T, std::index_sequence<I...>, std::void_t<decltype(T{(void(I), AnyField{})...})>>
    : std::true_type {};
template <class T, size_t N = 0>
constexpr size_t FieldCount() {
  if constexpr (Initialisable<T, std::make_index_sequence<N + 1>>::value) {
    return FieldCount<T, N + 1>();
  } else {
    return N;
  }
}

template <class T>
void ExpectCovered(const char* name, size_t keys, const std::vector<std::string>& excluded) {
  static_assert(std::is_aggregate_v<T>, "options structs of the run identity must be aggregates");
  EXPECT_EQ(FieldCount<T>(), keys + excluded.size())
      << name << " has " << FieldCount<T>() << " fields, its canonical serialisation " << keys
      << " keys and " << excluded.size()
      << " listed exclusions: a field was added (or removed) without its canonical key; add it to "
         "pipeline::canonical (src/pipeline/run_spec.cc) or list it here with the reason it does not shape results";
}

// The counter itself: known structs.
struct Three {
  int a = 0;
  double b = 0;
  std::string c;
};
struct Nested {
  Three t;
  std::vector<int> v;
};
static_assert(FieldCount<Three>() == 3);
static_assert(FieldCount<Nested>() == 2);

TEST(RunSpecFields, EveryOptionsFieldHasACanonicalKeyOrAListedReason) {
  ExpectCovered<IkOptions>("IkOptions", canonical::Ik({}).size(), {});
  ExpectCovered<WrenchSpaceOptions>("WrenchSpaceOptions", canonical::Wrench({}).size(),
                                    {"qhull_messages_to_stderr: diagnostics"});
  ExpectCovered<ReachQuery>("ReachQuery", canonical::Reach({}).size(), {});
  ExpectCovered<ManipOptOptions>("ManipOptOptions", canonical::Manip({}).size(), {});
  ExpectCovered<ArmResolveOptions>("ArmResolveOptions", 1, {});  // canonical "resolve_ik" of Manip and Cluster
  ExpectCovered<ClusterOptions>("ClusterOptions", canonical::Cluster({}).size(), {});
  ExpectCovered<HandModelOptions>("HandModelOptions", canonical::HandModel({}).size(), {});
  ExpectCovered<HandClosingOptions>("HandClosingOptions", canonical::Closing({}).size(), {});
  ExpectCovered<DistanceBoundOptions>("DistanceBoundOptions", canonical::Distance({}).size(),
                                      {"num_threads: the grid is the same for any thread count"});
  ExpectCovered<ClosingObjectOptions>("ClosingObjectOptions", canonical::ClosingObject({}).size(), {});
  ExpectCovered<MedialOptions>("MedialOptions", canonical::Medial({}).size(), {});
  ExpectCovered<CandidateOptions>("CandidateOptions", canonical::Candidates({}).size(),
                                  {"max_radius: PrepareObject sets it from the robot's hands"});
  ExpectCovered<PalmCandidateOptions>("PalmCandidateOptions", canonical::PalmCandidates({}).size(),
                                      {"line_contacts: PrepareObject sets it from the robot's hands"});
  ExpectCovered<PalmPlacementOptions>("PalmPlacementOptions", canonical::PalmPlacement({}).size(), {});
  ExpectCovered<MeshRepairOptions>("MeshRepairOptions", canonical::MeshRepair({}).size(), {});
  ExpectCovered<PlannerOptions>("PlannerOptions", canonical::Planner({}).size(),
                                {"use_reach_map: RunSpec::use_reach_map, a top-level key",
                                 "accept_coa: plan --rest sets it; the 'rest' key is its identity",
                                 "accept_grasp: plan --validate sets it; the 'validate' key is its identity"});
  // The seed sits inside "medial"; ObjectSetup's keys are medial, candidates, palm_candidates, mesh_repair.
  ExpectCovered<ObjectSetupOptions>("ObjectSetupOptions", canonical::ObjectSetup({}).size() + 1,
                                    {"scale: stored per object", "max_triangles: a refusal limit, not a result"});
  ExpectCovered<RestReachOptions>("RestReachOptions", canonical::Rest({}).at("projection").size(), {});
  ExpectCovered<StablePoseOptions>("StablePoseOptions", canonical::Rest({}).at("stable").size(), {});
  // Rest: poses, pose, h_min, h_max, base_map (its sha256), projection, stable (+ "split", a constant).
  ExpectCovered<RestSpec>("RestSpec", canonical::Rest({}).size() - 1, {"base_map: a path (base_map_sha256 is the key)"});
  ExpectCovered<ValidateSpec>("ValidateSpec", canonical::Validate({}).size() - 1,
                              {"enabled: the key is there only when it is"});
  // RunSpec: use_reach_map, arms_map and map_samples (the "arms_map" identity), planner, object, rest, validate.
  ExpectCovered<RunSpec>("RunSpec", 7,
                         {"robot: the run's robot record (profile and URDF hashes)", "seed: the run's seed column",
                          "grasps: budget", "patience: budget", "max_attempts: budget", "threads: same rows for any",
                          "checkpoint_interval_s: commits", "save_arms_map: an output path"});
}

// The keys are the ones the params carry: a changed value of each canonical key's field changes
// the params (spot checks of fields no earlier test list reached).
TEST(RunSpecFields, ChangedFieldsChangeTheParams) {
  const std::string base = CanonicalParams(RunSpec{}, "none").dump();
  auto changed = [&](auto edit) {
    RunSpec s;
    edit(s);
    return CanonicalParams(s, "none").dump() != base;
  };
  EXPECT_TRUE(changed([](RunSpec& s) { s.planner.ik.max_attempts = 3; }));
  EXPECT_TRUE(changed([](RunSpec& s) { s.planner.manip.resolve.ik.max_attempts = 2; }));
  EXPECT_TRUE(changed([](RunSpec& s) { s.planner.closing_object.distance.max_bytes = 1 << 20; }));
  EXPECT_TRUE(changed([](RunSpec& s) { s.object.medial.grid_cell = 0.01; }));
  EXPECT_TRUE(changed([](RunSpec& s) { s.object.palm.max_candidates = 10; }));
  EXPECT_TRUE(changed([](RunSpec& s) { s.object.repair.orient = false; }));
  EXPECT_TRUE(changed([](RunSpec& s) { s.object.repair.max_hole_area_fraction = 0.05; }));
  EXPECT_FALSE(changed([](RunSpec& s) { s.threads = 7; }));
  EXPECT_FALSE(changed([](RunSpec& s) { s.planner.closing_object.distance.num_threads = 3; }));
}

}  // namespace
}  // namespace bigrasp::pipeline
