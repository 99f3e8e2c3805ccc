// Test databases that look like the shards of one plan job: one robot, one run, some objects with
// grasps and counters whose content depends only on (object name, attempt), so that the same
// object planned into two files gives identical rows (as a deterministic planner does).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/rng.h"
#include "db/db_test_util.h"
#include "db/digest.h"
#include "db/grasp_db.h"

namespace bigrasp::db::testing {

struct ShardSpec {
  std::string robot = "pr2";
  std::string profile_sha256 = std::string(64, 'a');
  std::string params_json = R"({"arms_map":"arms.map sha256:0123","ik":{"tol_position":0.001},"mu":0.5})";
  uint64_t seed = 42;
  std::string host = "node1";
  std::string started_at = "2024-05-01T10:00:00Z";
  int grasps_per_object = 5;
  bool reverse = false;       // insert objects and grasps in reverse order
  int extra_runs_before = 0;  // unrelated runs inserted first (other seeds), to shift the run ids
};

inline ObjectRecord ShardObject(const std::string& name, ObjectStatus status = ObjectStatus::kDone) {
  ObjectRecord o;
  o.name = name;
  o.mesh_path = "/data/objects/" + name + ".obj";
  o.mesh_sha256 = std::string(63, 'c') + name.substr(0, 1);
  o.scale = 0.001;
  o.p_OM_O = Vec3(0.01, -0.02, 0.3 + name.size() * 0.01);
  o.torque_scale = 0.15;
  o.status = status;
  return o;
}

/// The grasp of `object` at `attempt`: the same values in every database.
inline GraspRecord ShardGrasp(const std::string& object, int64_t attempt, int64_t run_id, int64_t object_id) {
  Rng rng(std::hash<std::string>{}(object) * 1000003u + static_cast<uint64_t>(attempt));
  return RandomGrasp(rng, run_id, object_id, attempt, 4 + attempt % 5);
}

inline RunObjectStats ShardStats(const std::string& object, int64_t run_id, int64_t object_id, int grasps) {
  RunObjectStats t;
  t.run_id = run_id;
  t.object_id = object_id;
  t.attempts = 10 * grasps + static_cast<int64_t>(object.size());
  t.valid_grasps = grasps;
  t.bimanual_candidates = 100 + grasps;
  t.bimanual_hypotheses = 50;
  t.planning_time_s = 1.5;
  t.cluster_count = 7;
  t.wrench_count = 8;
  t.collision_count = 9;
  t.extra_json = R"({"next_attempt": 10})";
  return t;
}

/// Writes (or adds to) `path`: the spec's robot and run, then `objects` planned (status done,
/// grasps attempts 0..n-1 and counters) and `listed` objects registered but not planned (pending).
/// Returns the run id.
inline int64_t MakeShard(const std::string& path, std::vector<std::string> objects, const ShardSpec& spec = {},
                         const std::vector<std::string>& listed = {}) {
  GraspDb db = GraspDb::Open(path, OpenMode::kCreate);
  RobotRecord r;
  r.name = spec.robot;
  r.profile_sha256 = spec.profile_sha256;
  r.urdf_sha256 = std::string(64, 'b');
  const int64_t robot_id = db.UpsertRobot(r);
  for (int k = 0; k < spec.extra_runs_before; ++k) {
    RunRecord other;
    other.robot_id = robot_id;
    other.params_json = spec.params_json;
    other.seed = 1000 + k;
    db.BeginRun(other);
  }
  RunRecord run;
  run.robot_id = robot_id;
  run.params_json = spec.params_json;
  run.seed = spec.seed;
  run.threads = 2;
  run.host = spec.host;
  run.started_at = spec.started_at;
  const int64_t run_id = db.BeginRun(run);
  for (const std::string& name : listed) db.UpsertObject(ShardObject(name, ObjectStatus::kPending));
  if (spec.reverse) std::reverse(objects.begin(), objects.end());
  for (const std::string& name : objects) {
    const int64_t object_id = db.UpsertObject(ShardObject(name, ObjectStatus::kRunning));
    std::vector<GraspRecord> grasps;
    for (int a = 0; a < spec.grasps_per_object; ++a) grasps.push_back(ShardGrasp(name, a, run_id, object_id));
    if (spec.reverse) {
      // One transaction per grasp, last attempt first: other row ids, same content.
      for (auto it = grasps.rbegin(); it != grasps.rend(); ++it) db.InsertGrasps(std::vector<GraspRecord>{*it});
    } else {
      db.InsertGrasps(grasps);
    }
    db.UpsertRunStats(ShardStats(name, run_id, object_id, spec.grasps_per_object));
    db.SetObjectStatus(object_id, ObjectStatus::kDone);
  }
  db.FinishRun(run_id, R"({"shard": true})");
  return run_id;
}

/// The content digest of the database at `path`.
inline std::vector<ObjectDigest> DigestOf(const std::string& path, bool counters = true) {
  const GraspDb db = GraspDb::Open(path, OpenMode::kReadOnly);
  return ContentDigest(db, counters);
}

}  // namespace bigrasp::db::testing
