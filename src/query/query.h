// The online phase (paper Sec. V, Fig. 7): which stored bimanual grasps of an object the robot can
// reach for a given object pose, the whole-body configuration of one of them, and where to place
// the platform. Design and semantics: docs/query.md. One header, three files by job: query.cc
// (probes, predicate, RunQuery), whole_body.cc (SolveWholeBody), base_placement.cc (BasePlacement).
//
// Frames (docs/notation.md): W world, B robot base (the base map's root), C Center of Arms, O object,
// L / R grasp frames. A grasp stores X_OC, X_OL, X_OR; for an object pose X_BO it needs the Center of
// Arms at X_BC = X_BO * X_OC (the cluster centre), or anywhere in its manipulability cluster.
//
// Reachability predicate (the same one for the R*Tree path and the brute-force path):
//   probes k = 0..n-1 are fixed unit offsets u_k in R^6 (k = 0: zero; k = 1..12: +-e_i; then seeded
//   points uniform in the unit 6-ball); for a grasp with cluster extents [lo_i, hi_i] the offset is
//   d_i = u_i * (u_i >= 0 ? hi_i : -lo_i) (so the probes fill the grasp's asymmetric 6D ellipsoid and
//   the axis probes are exactly the cluster's end points), and the probe pose is
//   X_BC_k = X_BC * Translation(d_xyz) * Rotation(RotationExp(d_rpy)) (translate along C's own axes,
//   then rotate about C's own axes: the motions the cluster was measured along).
//   A probe is reachable when the base map's count at X_BC_k is >= min_count and > 0: ReachMap::Count with a
//   fixed base, ReachMap::CountFreeXY when the platform's planar x, y are free. A grasp is reachable
//   when at least one probe is.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "collision/scene_collision.h"
#include "core/types.h"
#include "db/grasp_db.h"
#include "geometry/mesh.h"
#include "kinematics/robot_profile.h"
#include "reach/reach_map.h"

namespace bigrasp::query {

struct QueryOptions {
  std::string object;                 ///< Object name in the database (bound SQL parameter).
  std::optional<double> min_epsilon;  ///< Only grasps with epsilon >= this (bound SQL parameter).
  int top = 10;                       ///< Ranked hits returned; 0 = all reachable grasps.
  /// false: the base sits at B (ReachMap::Count). true: the platform may translate freely in the x-y
  /// plane of B (ReachMap::CountFreeXY), i.e. "reachable after moving the platform".
  bool free_xy = false;
  uint32_t min_count = 1;  ///< A map cell with at least this many samples (and at least one) counts as reachable.
  int probes = 45;         ///< Probe poses per grasp (>= 1; 13 = centre + the 12 cluster axis ends).
  uint64_t probe_seed = 1;  ///< Seed of the random probes (k >= 13).
  /// R*Tree prefilter on p_OC (true) or a scan of every grasp of the object (false, the reference).
  bool use_rtree = true;
  /// m: the prefilter box is grown by this; must be >= every stored grasp's largest translational
  /// cluster extent (the planner's ClusterOptions::max_translation, 0.2 m by default, bounds them).
  double max_cluster_translation = 0.2;
  /// ReachedPositionBounds(base_map), if the caller keeps it between queries (it walks every map
  /// cell: tens of ms for a 200k-cell map). Computed per call when unset. Must belong to base_map.
  std::optional<db::Box3> base_bounds_B;
  /// Only grasps planned for one of these resting poses (grasps.rest_pose; plan --rest), plus the
  /// grasps planned without one. Unset: every grasp. MatchRestPoses picks them for an object pose.
  std::optional<std::vector<int64_t>> rest_poses;
  /// Only grasps whose physics verdict under this protocol (physics table, `bigrasp validate`;
  /// docs/physics.md) says they hold. Throws Error if the object has no verdict under it.
  std::optional<std::string> holds_protocol;
};

/// A stored resting pose that matches an object pose: its support face is down.
struct RestPoseMatch {
  int64_t pose = 0;
  double angle = 0;  ///< rad between the pose's support normal in O and gravity in O
};

/// The resting poses of `poses` (rest_poses rows) whose support face points down at object
/// orientation R_BO (B z up): the support normal in O, n_O = R_SO^T (0, 0, -1), within
/// `tolerance` (rad) of gravity in O, g_O = R_BO^T (0, 0, -1). Sorted by angle (then pose);
/// `nearest` (if given) gets the closest pose whatever the tolerance (pose -1 if none is stored).
std::vector<RestPoseMatch> MatchRestPoses(const std::vector<db::RestPoseRecord>& poses, const Mat3& R_BO,
                                          double tolerance, RestPoseMatch* nearest = nullptr);

/// The resting-pose rule of `bigrasp query` (docs/query.md, "Resting poses"), shared by the CLI and
/// the Python module: when the object has stored resting poses (plan --rest), options->rest_poses
/// gets the poses whose support face is down at X_BO (within `tolerance` rad, MatchRestPoses), and
/// `line` says which; when none matches, rest_poses stays unset (every grasp) and `line` says so
/// (matched = false). An object without resting poses (or unknown: RunQuery reports it) leaves the
/// options as they are and `line` empty.
struct RestPoseSelection {
  bool matched = false;
  std::string line;
};
RestPoseSelection SelectRestPoses(const db::GraspDb& db, const Mat3& R_BO, double tolerance,
                                  QueryOptions* options);

/// Fixed unit probe offsets (see the file comment): result[k] = (u_x, u_y, u_z, u_roll, u_pitch,
/// u_yaw), |u| <= 1. Deterministic in (n, seed).
std::vector<Vec6> ProbeOffsets(int n, uint64_t seed);
/// The probe pose X_BC_k for cluster centre X_BC, stored extents and unit offset u (see above).
Pose ProbePose(const Pose& X_BC, const std::array<double, db::kClusterExtents>& extents, const Vec6& u);
/// Its translation p_CP in the cluster frame C: ProbePose(X_BC, e, u).translation() = X_BC * p_CP.
Vec3 ProbeTranslation(const std::array<double, db::kClusterExtents>& extents, const Vec6& u);

/// Bounding box (in the map's root frame, m) of the centres of the map's non-zero cells, grown by
/// half a cell: every pose with a non-zero Count lies inside. Empty map: min > max.
db::Box3 ReachedPositionBounds(const ReachMap& map);

struct QueryHit {
  int64_t grasp_id = 0;
  int64_t attempt = 0;
  double epsilon = 0, manip_left = 0, manip_right = 0, cluster_volume = 0;
  Pose X_BC;               ///< Needed Center of Arms pose (cluster centre) in B.
  int reachable_probes = 0;  ///< Probes with count >= min_count.
  int best_probe = -1;       ///< Probe with the largest count.
  uint32_t best_count = 0;   ///< Its count.
  /// Ranking score in [0, 1] (docs/query.md): (epsilon / max epsilon) * (min manipulability / max)
  /// * (cluster volume / max) * (reachable probes / probes), maxima over the reachable grasps.
  double score = 0;
};

struct QueryStats {
  int64_t object_grasps = 0;   ///< Grasps of the object (with epsilon >= min_epsilon and rest_poses).
  int64_t candidates = 0;      ///< Grasps tested against the map (after the R*Tree box).
  int64_t reachable = 0;       ///< Grasps the predicate accepted.
  db::Box3 box_O;              ///< The prefilter box in O (unbounded when use_rtree is false).
  /// Whether the box went through the R*Tree join: false when use_rtree is false, and when the box
  /// holds at least as many R*Tree entries (of all objects) as the object has grasps (then the
  /// object's rows are scanned with the same exact box test: same grasps, less work).
  bool rtree_used = false;
  double seconds = 0;          ///< Wall time of RunQuery.
};

struct QueryResult {
  int64_t object_id = 0;
  std::vector<QueryHit> hits;  ///< Reachable grasps by descending score (ties: ascending id).
  QueryStats stats;
};

/// Ranks the stored grasps of object `options.object` that the base map reaches for the object pose
/// X_BO (object frame O in the base frame B). Throws Error "query '<db>': no object named '<name>'"
/// for an unknown object (the name is a bound parameter), "query: base map ..." if base_map is not
/// a base map of `profile`, and for bad options. Deterministic.
QueryResult RunQuery(const db::GraspDb& db, const RobotProfile& profile, const ReachMap& base_map,
                     const Pose& X_BO, const QueryOptions& options);

/// The reachability predicate for one grasp (exposed for tests and the brute-force reference):
/// fills hit->reachable_probes / best_probe / best_count and returns reachable_probes > 0.
bool EvaluateGrasp(const ReachMap& base_map, const Pose& X_BO, const db::GraspRecord& grasp,
                   const std::vector<Vec6>& probes, const QueryOptions& options, QueryHit* hit);

// ---- whole-body solve -----------------------------------------------------------------------------

/// kSolved: hands verified by FK, joints within limits and (when a collision scene is given) the
/// final configuration is collision-free. kInCollision: verified like kSolved, but every verified
/// configuration found collides (body vs object, or self-collision). kNotReached: no verified one.
enum class SolveStatus { kSolved, kNotReached, kInCollision };
const char* SolveStatusName(SolveStatus s);  // "solved" / "not_reached" / "in_collision"

/// The final whole-body collision check is the planner's scene (collision/scene_collision.h:
/// the robot's URDF collision shapes and the object's mesh in O) in SceneCollision::kHeld mode,
/// at a configuration q_robot with the object at X_BO:
///   - every link that is not a hand link (profile `hands.*.links`: hand base, palm, fingers) vs
///     the object: touching or penetrating counts. Hand links vs the object are NOT checked: the
///     closed fingers touch the object at their contacts by construction (and the palm may touch).
///   - self-collision of all links incl. the hands (closed fingers vs the other hand, the other arm
///     or the torso count), except the profile's ignored pairs (adjacent links, ignore_pairs, SRDF
///     disables) and pairs of two links of the same hand.
/// The object mesh is a surface: a link entirely inside a closed object without touching its
/// surface is not reported.

struct SolveOptions {
  int max_rounds = 30;              ///< Rounds of "body toward arms, arms toward body".
  double step_translation = 0.01;   ///< m: Center of Arms step of the arms' re-solve.
  double step_rotation = 0.05;      ///< rad
  double tol_position = 1e-3;       ///< m: final hand position error allowed (each hand).
  double tol_rotation = 1e-2;       ///< rad
  uint64_t seed = 1;                ///< Random restarts of the base chain IK.
  /// Start poses of the arms' Center of Arms tried (>= 1): the stored one, then 0.7 x the cluster's
  /// axis ends and interior probes. Without collision scene the first verified start ends the
  /// search; with one, the first verified collision-free start (colliding ones keep searching).
  int starts = 25;
};

struct WholeBodySolution {
  SolveStatus status = SolveStatus::kNotReached;
  int64_t grasp_id = 0;
  VecX q_robot;                     ///< Full robot configuration (fingers closed as stored).
  /// The stored <mimic> finger joints whose values differ from what q_robot gives them (adaptive
  /// closing); FK of (q_robot, joint_overrides) poses the hands as stored.
  JointOverrides joint_overrides;
  /// Base chain + arms + finger joints (mimic joints included), by name.
  std::map<std::string, double> joints;
  /// Verification by FK of the full robot: |p| (m) and angle (rad) of X_BG(side, q_robot) against
  /// X_BO * X_OL / X_BO * X_OR.
  double left_position_error = 0, left_rotation_error = 0;
  double right_position_error = 0, right_rotation_error = 0;
  /// Distance between the body's Center of Arms (base chain FK) and the stored X_OC moved into B:
  /// how far inside the cluster the solution went (m, rad).
  double coa_shift_position = 0, coa_shift_rotation = 0;
  int rounds = 0;
  /// true iff every finger joint of both hands had a value in the grasp record (then q_robot has
  /// the stored closed fingers; otherwise the missing ones are at the profile's open values).
  bool stored_fingers = false;
  bool collision_checked = false;   ///< A collision scene was given and a verified q was checked.
  /// Colliding pairs of the returned q_robot (status kInCollision), else empty.
  std::vector<SceneCollision::Pair> collisions;
  int starts_tried = 0;             ///< Start poses run (1 = the stored Center of Arms sufficed).
  int colliding_starts = 0;         ///< Of those, verified but colliding.
};

/// The paper's online whole-body IK for one stored grasp and object pose X_BO (base fixed at B):
/// arms start at the stored joints (C at the stored X_OC); the base chain (platform yaw + hip) is
/// solved toward X_BO * X_OC_arms; the arms' Center of Arms is then moved toward the body's
/// (ResolveArmsForCenterOfArms keeps both hands on X_OL, X_OR) in small steps; repeat until both
/// agree. Verified iff the FK check is within tol_position / tol_rotation for both hands and all
/// joints are within limits. Fingers: the record's stored (closed) values; any finger joint the
/// record lacks stays at the profile's open value.
/// collision: null = no collision check (status kSolved / kNotReached only). Otherwise a verified
/// configuration is checked (SceneCollision::CollidingPairs, kHeld, at X_OB = X_BO^-1; one
/// workspace per call); a colliding one makes the search go on
/// with the next start pose (up to options.starts), and kInCollision is returned (with the pairs of
/// the verified start with the fewest pairs) if no start is collision-free. Deterministic in
/// options.seed. Throws Error if a stored joint is not in the robot.
WholeBodySolution SolveWholeBody(const RobotProfile& profile, const db::GraspRecord& grasp,
                                 const Pose& X_BO, const SolveOptions& options,
                                 const SceneCollision* collision = nullptr);

/// The object mesh for the final collision check of `object` (a database record): loaded from
/// `override_path` if non-empty, else from object.mesh_path, with object.scale (mesh units ->
/// metres, the same frame O the planner used). Throws Error with one line naming the file, e.g.
/// "query --solve: object 'vase': load mesh '/old/vase.obj': no such file (pass --object-mesh PATH
/// or --no-collision-check)", or naming the object if the record has no mesh path.
TriangleMesh LoadObjectMesh(const db::ObjectRecord& object, const std::string& override_path = "");

// ---- base placement -------------------------------------------------------------------------------

struct PlacementOptions {
  double radius = 1.5;   ///< m: half size of the square grid of platform positions around the object.
  double step = 0.05;    ///< m: grid spacing.
  int yaws = 4;          ///< Platform yaw values k * 2 pi / yaws.
  int top = 10;          ///< Ranked placements returned.
  QueryOptions query;    ///< object, min_epsilon, min_count, probes (13 by default here); free_xy unused.
  /// The map count says only that some Center of Arms pose in a grasp's cluster is in a reached
  /// cell: the platform may still stand in the object, an arm may pass through the torso, or the
  /// 4-DoF body may miss the cell's pose. So the verify_top best-scored placements are checked
  /// with the whole-body solve (SolveWholeBody, with the collision scene when one is given) and
  /// only those that pass are ranked. 0 = the unverified score ranking.
  int verify_top = 10;
  /// Grasps tried per verified placement: the best ones by RunQuery score at that base pose (the
  /// same predicate the count used), in that order, until one is solved.
  int grasps_per_placement = 3;
  SolveOptions solve;    ///< Options of each whole-body solve of the verification.
  PlacementOptions() { query.probes = 13; }
};

/// One grasp tried at a placement by the verification.
struct PlacementAttempt {
  int64_t grasp_id = 0;
  double score = 0;               ///< Its RunQuery score at this base pose.
  WholeBodySolution solution;     ///< SolveWholeBody at X_BO = X_WB^-1 * X_WO.
};

struct Placement {
  double x = 0, y = 0, yaw = 0;  ///< X_WB (m, rad).
  int reachable_grasps = 0;      ///< The score: grasps the fixed-base predicate accepts here.
  bool verified = false;         ///< The whole-body solve ran here (verify_top > 0, among the best).
  /// Best outcome over the attempts (solved > in_collision > not_reached); meaningful if verified.
  SolveStatus status = SolveStatus::kNotReached;
  std::vector<PlacementAttempt> attempts;  ///< In the order tried; the last one is the solved one if any.
  double verify_seconds = 0;     ///< Wall time of the attempts.
  /// The attempt that decided the status: the solved one, else the in_collision one with the fewest
  /// pairs, else the first. Null if not verified.
  const PlacementAttempt* Decisive() const;
};

struct PlacementResult {
  int nx = 0, ny = 0;
  double x0 = 0, y0 = 0, step = 0;  ///< Cell (ix, iy) is at (x0 + ix * step, y0 + iy * step).
  std::vector<int> best_count;      ///< [ix + nx * iy]: max over yaws of the reachable grasps.
  /// verify_top > 0: only verified placements whose status is kSolved, in score order (descending
  /// count, ties: grid order), at most `top`. verify_top = 0: the unverified score ranking.
  std::vector<Placement> ranked;
  /// verify_top > 0: the verify_top best-scored placements with their outcomes (score order).
  std::vector<Placement> checked;
  int64_t scored_placements = 0;    ///< (x, y, yaw) with a count > 0.
  int64_t grasps = 0;               ///< Grasps considered (epsilon filter).
  int64_t reachable_somewhere = 0;  ///< Grasps reachable from some x, y (CountFreeXY prefilter).
  Vec3 p_WO = Vec3::Zero();
  double seconds = 0;               ///< Wall time of BasePlacement, verification included.
  double verify_seconds = 0;        ///< Of which the verification.
  int solves = 0;                   ///< SolveWholeBody calls of the verification.
};

/// Platform poses X_WB = (x, y, yaw) around an object at X_WO from which the most grasps of the
/// object are reachable (fixed-base predicate at each grid pose). Grasps not reachable from any x, y
/// (the free-xy predicate) are skipped first. With options.verify_top > 0 the best-scored
/// placements are verified (see PlacementOptions::verify_top; `collision` = the final collision
/// check of SolveWholeBody, null = FK / IK verification only) and only passing ones are ranked.
/// Throws Error as RunQuery, and for bad options.
PlacementResult BasePlacement(const db::GraspDb& db, const RobotProfile& profile,
                              const ReachMap& base_map, const Pose& X_WO,
                              const PlacementOptions& options,
                              const SceneCollision* collision = nullptr);

}  // namespace bigrasp::query
