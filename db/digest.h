// Content digest of a grasp database: what it holds, independent of row ids and insertion order
// (docs/database.md, "db digest"). Two databases with the same rows (a single-process plan of a
// library and the `db merge` of its shards, say) have the same digest; one double that differs by
// one ulp changes it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "db/grasp_db.h"

namespace bigrasp::db {

/// One object's share of the digest.
struct ObjectDigest {
  std::string name;
  std::string status;   // ObjectStatusName
  int64_t grasps = 0;   // all runs
  std::string sha256;   // hex; see ContentDigest
  bool operator==(const ObjectDigest& o) const {
    return name == o.name && status == o.status && grasps == o.grasps && sha256 == o.sha256;
  }
};

/// The identity of a run without its row id: SHA-256 (hex) over its robot's name, profile_sha256
/// and urdf_sha256, the seed and the parameters as canonical JSON (keys sorted, no spaces). `db
/// merge` maps runs by it; provenance (host, times, threads, git sha) is not part of it.
std::string RunIdentity(const RobotRecord& robot, const RunRecord& run);
/// The run parameters as canonical JSON text; throws Error if params_json is not JSON.
std::string CanonicalParams(const std::string& params_json);
/// The one run-identity test of the parameters, used by resume (pipeline::FindRun), merge and
/// digest: equal canonical JSON (key order and spacing of the stored text do not matter).
bool SameParams(const std::string& params_a, const std::string& params_b);
/// SHA-256 (hex) of CanonicalParams(params_json): the short name of a run's parameters
/// (pipeline::ParamsSha256, `db merge`'s report).
std::string ParamsSha256(const std::string& params_json);

/// Canonical bytes of one grasp: every field except its ids (run_id, object_id, id): attempt,
/// poses, joints, qualities, cluster volume and extents, candidates, contacts in stored order.
/// Doubles as their 64-bit patterns, strings length-prefixed, so nothing aliases.
std::string GraspContent(const GraspRecord& g);

/// One digest per object, sorted by name (bytewise). An object's sha256 covers its name,
/// mesh_sha256, scale, com, torque_scale, status and error, then (if `counters`) the integer
/// counters of its run_object_stats rows (attempts, valid_grasps, bimanual_candidates,
/// bimanual_hypotheses, cluster_count, wrench_count, collision_count; never the times) and its
/// grasps, both sorted by (RunIdentity, attempt), each with its physics verdicts (schema 5; every
/// field, params as canonical JSON) when it has any. Without `mesh_file` the mesh_sha256 is left out
/// (hashed as empty): plans of two files with the same geometry (an inward-wound copy, another
/// format) compare equal when their results are.
std::vector<ObjectDigest> ContentDigest(const GraspDb& db, bool counters = true, bool mesh_file = true);

/// What `bigrasp db digest` prints: "<name> <status> <grasps> <sha256>" per object, then
/// "total <objects> <grasps> <sha256 of the object lines>".
std::string FormatDigest(const std::vector<ObjectDigest>& digest);

}  // namespace bigrasp::db
