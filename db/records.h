// Plain records of the grasp database (schemas/grasp_db.sql, docs/database.md). The planner fills
// these; the db layer stores them. No dependency on the planner.
//
// Frames (docs/notation.md): every pose, point and normal is in the object frame O (the mesh's own
// frame after scaling). SI units (m, rad, s). Quaternions (w, x, y, z).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"

namespace bigrasp::db {

/// A pose stored as 7 numbers. Round-trips bit-exactly through the database (unlike a Pose, whose
/// rotation matrix would be re-derived from the quaternion).
struct PoseRecord {
  double x = 0, y = 0, z = 0;                 // translation (m)
  double qw = 1, qx = 0, qy = 0, qz = 0;      // unit quaternion
  /// From a rigid transform; the quaternion gets the canonical sign qw >= 0.
  static PoseRecord FromPose(const Pose& X);
  /// To a rigid transform (quaternion normalised).
  Pose ToPose() const;
  bool operator==(const PoseRecord& o) const;
};

struct RobotRecord {
  int64_t id = 0;               // set by the database
  std::string name;
  std::string profile_sha256;   // hex SHA-256 of the profile file
  std::string urdf_sha256;      // hex SHA-256 of the URDF
  std::string profile_json = "{}";  // the profile itself (valid JSON)
  std::string created_at;       // UTC ISO-8601; filled on insert if empty
};

/// Bulk-generation state of an object (docs/planner.md, "Statuses"). kRunning only while a plan works
/// on it; a plan ends every object it started as kDone (grasps asked for are stored), kExhausted (the
/// per-object budget ran out, or fewer than 2 grasp candidates; error = the reason), kFailed (broken
/// input; error = the error line) or kInterrupted (SIGINT; a re-run resumes it).
enum class ObjectStatus { kPending, kRunning, kDone, kFailed, kExhausted, kInterrupted };
/// "pending", "running", "done", "failed", "exhausted", "interrupted".
const char* ObjectStatusName(ObjectStatus s);
/// Inverse of ObjectStatusName; throws Error on an unknown name.
ObjectStatus ObjectStatusFromName(const std::string& name);

struct ObjectRecord {
  int64_t id = 0;               // set by the database
  std::string name;             // unique key
  std::string mesh_path;
  std::string mesh_sha256;
  double scale = 1.0;           // mesh units -> metres (> 0)
  Vec3 p_OM_O = Vec3::Zero();   // centre of mass in O (m), torque reference point
  double torque_scale = 1.0;    // rho (m, > 0): torques are (p - com) x f / rho
  ObjectStatus status = ObjectStatus::kPending;
  std::string error;            // one line: the error if kFailed, the reason if kExhausted
  std::string updated_at;       // UTC ISO-8601; set by the database
};

struct RunRecord {
  int64_t id = 0;               // set by BeginRun
  int64_t robot_id = 0;
  std::string params_json = "{}";  // every setting that shaped results (valid JSON object)
  uint64_t seed = 0;
  int threads = 0;
  // Provenance; BeginRun fills empty ones from core/version.h.
  std::string version, git_sha, host, cpu, started_at;
  std::optional<std::string> finished_at;  // set by FinishRun
  std::optional<std::string> stats_json;   // set by FinishRun
};

/// Per (run, object) counters behind the paper's Table I. Sums, not averages (so that a resumed
/// run can add to them); the averages are derived (see schemas/grasp_db.sql, RunObjectStats::*).
struct RunObjectStats {
  int64_t run_id = 0, object_id = 0;
  int64_t attempts = 0;              // planner attempts made
  int64_t valid_grasps = 0;          // grasps stored
  int64_t bimanual_candidates = 0;   // two-hand candidates evaluated
  int64_t bimanual_hypotheses = 0;   // bimanual grasps generated (IK solved), valid or not
  double planning_time_s = 0;        // sum of per-attempt planning times (thread-seconds)
  int64_t cluster_count = 0;  double cluster_time_s = 0;    // manipulability cluster computations
  int64_t wrench_count = 0;   double wrench_time_s = 0;     // wrench space computations
  int64_t collision_count = 0; double collision_time_s = 0; // collision checks
  std::string extra_json = "{}";     // anything else (valid JSON)

  // Table I rows (NaN when the denominator is 0).
  double TimePerValidGrasp() const;
  double CandidatesPerValidGrasp() const;
  double HypothesesPerValidGrasp() const;
  double ClusterTimePerHypothesis() const;
  double WrenchTimePerHypothesis() const;
  double CollisionTimePerCheck() const;
};

/// The type of a hand's grasp candidate (schema 3): the paper's medial-axis power grasp, or a palm
/// pressed on a face too big for one hand (docs/objects.md, "Palm candidates").
enum class CandidateKind { kMedial, kPalm };
/// "medial" / "palm".
const char* CandidateKindName(CandidateKind k);
/// Inverse of CandidateKindName; throws Error on an unknown name.
CandidateKind CandidateKindFromName(const std::string& name);

/// A resting pose of an object (rest_poses row): X_SO = the object in the support frame S (z up,
/// origin on the plane below the centre of mass).
struct RestPoseRecord {
  int64_t object_id = 0;
  int64_t pose = 0;            // index, most probable first
  double probability = 0;      // in [0, 1]
  PoseRecord X_SO;
  bool operator==(const RestPoseRecord& o) const {
    return object_id == o.object_id && pose == o.pose && probability == o.probability && X_SO == o.X_SO;
  }
};

/// A contact. The database (schema 4) stores p_OQ_O and n_O as float32: a read gives back the
/// values rounded to the nearest float32 (each coordinate within 2^-24 of its magnitude: <= 0.06 um
/// below 2 m; AsStored() gives the exact values a read returns).
struct ContactRecord {
  char hand = 'L';              // 'L' or 'R'
  std::string link;             // link of the finger/palm that touches
  Vec3 p_OQ_O = Vec3::Zero();   // contact point in O (m)
  Vec3 n_O = Vec3::UnitZ();     // outward unit surface normal of the object at Q, in O
  bool operator==(const ContactRecord& o) const;
};

/// A physics verdict of one grasp under one protocol (schema 5, physics table; docs/physics.md).
struct PhysicsRecord {
  int64_t grasp_id = 0;
  std::string protocol;
  bool holds = false;
  bool holds_strict = false;
  double slip_m = 0, slip_rad = 0;  // worst displacement (m) and rotation (rad) over the directions
  std::string worst_direction;      // "+x" ... "-z", or "" when the push never ran
  double sim_s = 0;                 // simulated seconds
  std::string reason;               // why it does not hold ("" when it holds)
  std::string params_json = "{}";   // protocol and model parameters (valid JSON)
  bool operator==(const PhysicsRecord& o) const {
    return grasp_id == o.grasp_id && protocol == o.protocol && holds == o.holds && holds_strict == o.holds_strict &&
           slip_m == o.slip_m && slip_rad == o.slip_rad && worst_direction == o.worst_direction && sim_s == o.sim_s &&
           reason == o.reason && params_json == o.params_json;
  }
};

/// Number of entries of GraspRecord::cluster_extents.
inline constexpr int kClusterExtents = 12;

struct GraspRecord {
  int64_t id = 0;               // set by the database on insert (0 before)
  int64_t run_id = 0;
  int64_t object_id = 0;
  int64_t attempt = 0;          // the planner's deterministic attempt index (>= 0)
  PoseRecord X_OL;              // left grasp frame (GCP L) in O
  PoseRecord X_OR;              // right grasp frame (GCP R) in O
  PoseRecord X_OC;              // Center of Arms in O
  std::map<std::string, double> joints;  // joint name -> value (rad or m): both arms, both hands closed
  double epsilon = 0;           // wrench-space quality
  double gws_volume = 0;        // grasp wrench space volume
  double manip_left = 0;        // manipulability of the left / right arm
  double manip_right = 0;
  double cluster_volume = 0;    // 6D manipulability cluster volume (m^3 rad^3), > 0
  /// [lo_x, hi_x, lo_y, hi_y, lo_z, hi_z, lo_roll, hi_roll, lo_pitch, hi_pitch, lo_yaw, hi_yaw]:
  /// cluster bounds as offsets from X_OC along the CoA frame's axes (m, rad); lo <= 0 <= hi.
  std::array<double, kClusterExtents> cluster_extents{};
  std::optional<int64_t> left_candidate, right_candidate;  // single-hand candidate indices
  CandidateKind left_kind = CandidateKind::kMedial;       // candidate type of each hand
  CandidateKind right_kind = CandidateKind::kMedial;
  std::optional<int64_t> rest_pose;     // the object's resting pose (rest_poses.pose); none = free
  std::vector<ContactRecord> contacts;  // both hands; at least one
  /// plan --validate: the physics verdict computed before the grasp was stored. InsertGrasps writes
  /// it into the physics table with the grasp (its grasp_id set to the new row's id). Not part of
  /// the grasps row: reads leave it unset, and operator== ignores it.
  std::optional<PhysicsRecord> physics;
  /// Field-wise equality (doubles compared exactly); ids compared too; not `physics`.
  bool operator==(const GraspRecord& o) const;
};

/// `g` exactly as GraspDb stores it and reads it back (schema 4, docs/database.md "Blob layouts"):
/// the contacts' points and normals rounded to float32; every other field is stored bit-exactly.
GraspRecord AsStored(GraspRecord g);

/// The columns of a grasp the online query's reachability predicate and score need
/// (GraspDb::ForEachSummary): no contacts, no joints, no hand poses.
struct GraspSummary {
  int64_t id = 0, attempt = 0;
  PoseRecord X_OC;
  double epsilon = 0, manip_left = 0, manip_right = 0, cluster_volume = 0;
  std::array<double, kClusterExtents> cluster_extents{};
  std::optional<int64_t> rest_pose;  ///< grasps.rest_pose (plan --rest); none = planned free
};

/// Axis-aligned box in O (m), closed: min <= p <= max.
struct Box3 {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  bool Contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

}  // namespace bigrasp::db
