// A library run's specification: every option that shapes the grasps a run stores, turned into
// canonical parameters (the run's identity in the database) and their hash. The CLI, the MPI driver
// and the tests build a RunSpec; pipeline/plan_object.h plans objects with it.
//
// Identity: two runs are the same run (a resume continues it, `db merge` joins it) when robot
// (profile and URDF hashes), seed and CanonicalParams() agree. The parameters cover the planner's,
// the object setup's, the hand model's and the hand closing's options, the arms map (by content
// hash, not path), the software version and kPlannerRevision, so resuming after an algorithm change
// starts a new run instead of mixing old and new grasps. Budgets (grasps per object, patience,
// max attempts) and the thread count are not part of it: they decide how many attempts run, not
// what an attempt gives.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "geometry/stable_poses.h"
#include "planner/object_setup.h"
#include "planner/planner.h"
#include "reach/rest_reach.h"

namespace bigrasp::pipeline {

/// Bumped whenever the same inputs give different grasps (an algorithm change), so that such a
/// build never resumes or merges into an older run. Kept with the version in every run's params.
/// History: 1 = per-object seeds (ObjectSeed), closing and hand-model options in the identity;
/// 2 = palm candidates (grasp/palm_candidates.h) join the medial ones; 3 = grasps whose stored
/// contacts lie off the object or their link are dropped (stored_contact_tolerance), palm-only hands
/// use palm candidates only, with line contacts (and the changes of 7c17b91 and 6224109, which
/// came after revision 2 without a bump).
inline constexpr int kPlannerRevision = 3;

/// `plan --rest`: grasps planned for the object resting on a table (docs/planner.md, "Resting
/// poses"). Off unless poses > 0 or pose >= 0.
struct RestSpec {
  int poses = 0;      ///< --rest K: the K most probable stable poses (ComputeStablePoses order)
  int pose = -1;      ///< --rest-pose I: only stable pose I (0 = the most probable); excludes poses
  double h_min = 0.6, h_max = 0.9;  ///< table heights (m) along B's z (--rest-height MIN:MAX)
  std::string base_map;             ///< the base map file (robot pose chain B -> C), required
  std::string base_map_sha256;      ///< its content hash (set by MakePlanSetup; the identity)
  RestReachOptions projection;      ///< the projected map (reach/rest_reach.h)
  StablePoseOptions stable;         ///< the resting poses
  bool enabled() const { return poses > 0 || pose >= 0; }
};

/// Attempt indices of resting pose slot k (k-th pose planned) start at k * kRestAttemptStride, so
/// every pose has its own attempt stream within the object's one (run, object, attempt) key space.
inline constexpr uint64_t kRestAttemptStride = uint64_t{1} << 32;

/// `plan --validate`: only grasps that hold in the physics check are stored (physics/grasp_physics.h;
/// docs/physics.md). Off by default; then not in the identity.
struct ValidateSpec {
  bool enabled = false;
  std::string protocol = "dexgraspbench";  ///< PhysicsProtocol::Named
  double mass = 0.0;       ///< > 0: the object's fixed mass (kg); else density
  double density = 200.0;  ///< kg/m^3
};

struct RunSpec {
  std::string robot;          ///< robot profile (JSON) path
  uint64_t seed = 1;          ///< run seed; object k's attempts draw from ObjectSeed(seed, name)
  // Budgets (not part of the identity).
  int grasps = 100;           ///< valid grasps per object
  uint64_t patience = kDefaultPatience;
  uint64_t max_attempts = kDefaultMaxAttempts;
  int threads = 0;            ///< planner threads per process (0 = all cores)
  double checkpoint_interval_s = 1.0;
  // The arms reachability map (line 3): a file, or built from (map_samples, seed).
  bool use_reach_map = true;
  std::string arms_map;       ///< map file; empty = build one
  uint64_t map_samples = 0;   ///< samples of a built map (0 = the default)
  std::string save_arms_map;  ///< save a built map here
  PlannerOptions planner;     ///< use_reach_map is set from the field above
  ObjectSetupOptions object;  ///< object.scale is the default scale of library entries
  RestSpec rest;              ///< plan --rest (off by default; then not in the identity)
  ValidateSpec validate;      ///< plan --validate (off by default; then not in the identity)
};

/// The content identity of the arms map a run uses, e.g. {"file_sha256": "..."} or
/// {"built": {"samples": N, "seed": S}}; "none" without map.
nlohmann::json ArmsMapIdentity(const RunSpec& spec, const std::string& map_file_sha256);

/// Every result-shaping option of `spec` plus `arms_map` (ArmsMapIdentity), the version and
/// kPlannerRevision, as one JSON object with a fixed key order (nlohmann sorts keys). Built from the
/// per-struct serialisations below; tests/pipeline/run_spec_fields_test.cc counts each struct's
/// fields (by aggregate initialisation) against its keys and its listed exclusions, so a field
/// added without a canonical key fails it.
nlohmann::json CanonicalParams(const RunSpec& spec, const nlohmann::json& arms_map);

/// One serialisation per options struct of a run's identity (keys as in CanonicalParams).
namespace canonical {
nlohmann::json Ik(const IkOptions& o);
nlohmann::json Wrench(const WrenchSpaceOptions& o);  ///< not qhull_messages_to_stderr (diagnostics)
nlohmann::json Reach(const ReachQuery& o);
nlohmann::json Manip(const ManipOptOptions& o);
nlohmann::json Cluster(const ClusterOptions& o);
nlohmann::json HandModel(const HandModelOptions& o);
nlohmann::json Closing(const HandClosingOptions& o);
nlohmann::json Distance(const DistanceBoundOptions& o);  ///< not num_threads (results do not depend on it)
nlohmann::json ClosingObject(const ClosingObjectOptions& o);
nlohmann::json Medial(const MedialOptions& o);
nlohmann::json Candidates(const CandidateOptions& o);  ///< not max_radius (the robot's hands set it)
nlohmann::json PalmCandidates(const PalmCandidateOptions& o);  ///< not line_contacts (the robot's hands set it)
nlohmann::json PalmPlacement(const PalmPlacementOptions& o);
nlohmann::json MeshRepair(const MeshRepairOptions& o);
/// Not use_reach_map (RunSpec's, a top-level key) nor accept_coa (plan --rest sets it: the "rest" key)
/// nor accept_grasp (plan --validate sets it: the "validate" key).
nlohmann::json Planner(const PlannerOptions& o);
/// medial, candidates, palm_candidates (the seed inside medial), mesh_repair; not scale (stored per object) nor
/// max_triangles (a refusal limit: a mesh over it is refused, not planned differently).
nlohmann::json ObjectSetup(const ObjectSetupOptions& o);
/// Not base_map (a path; its file_sha256 is the identity).
nlohmann::json Rest(const RestSpec& r);
/// Not enabled (the key is present only when it is).
nlohmann::json Validate(const ValidateSpec& v);
}  // namespace canonical

/// Hex SHA-256 of CanonicalParams(...).dump(): a short name for a run's identity.
std::string ParamsSha256(const nlohmann::json& params);

/// The seed of one object's attempts: a mix of the run seed and the object's name (its key in the
/// database), so that an object's grasps are the same whether it is planned alone, in a library,
/// in a shard or on any MPI rank (attempt a then draws from Rng::ForStream(ObjectSeed(...), a)).
uint64_t ObjectSeed(uint64_t run_seed, const std::string& object_name);

}  // namespace bigrasp::pipeline
