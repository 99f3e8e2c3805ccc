// Algorithm 1 of the paper (PlanBimanualGrasp) and the deterministic, thread-pooled run over
// attempts. Docs: docs/planner.md.
//
// Frames: O object, L / R left / right grasp frames, C Center of Arms, B robot base.
// A candidate k becomes a hand pose for each hand h (ComputeEEFPose):
//   X_OG[h][k] = CandidateGraspFrame(candidate k, standoff + i * backoff_step, roll)
// with the grasp frame's z axis the approach direction (into the object), y the hand orientation,
// origin at the approach point (the medial sphere centre) backed out along the approach, where i is
// the smallest of 0..max_backoffs at which the open hand does not collide with the object (the
// reference implementation backs off 5 mm at a time, up to 10 times). Candidates whose open hand
// collides at every back-off are not usable by that hand. Computed once per context.
//
// One attempt (index a, random numbers from Rng::ForStream(seed, a)) is one run of Algorithm 1:
//  1  gc1 <- a random candidate whose open left hand at X_OG[gc1] is free of the object
//  2  p1 = X_OL = X_OG[gc1]
//  3  GC2 <- candidates whose X_LR = p1^-1 X_OG[k] the arms reachability map marks reachable
//  4- while GC2 is not empty (and fewer than max_pairs were tried): gc2 <- random, removed;
//     p2 = X_OR = X_OG[gc2]; IK of the arms chain for X_LR with random restarts; collision check of
//     the whole robot (open hands) against the object and itself; close both hands (Embree);
//     force closure of the union of contacts (6D wrench hull); Algorithm 2; manipulability
//     cluster; a cluster of zero volume is discarded; else the attempt returns its grasp.
// The robot's body is placed from the arms solution: X_OB = X_OC * X_CB(q_base = zero), i.e. the
// platform and hip joints are at zero for the offline check (the online query moves them).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/phase_times.h"
#include "core/types.h"
#include "geometry/mesh.h"
#include "grasp/contact.h"
#include "grasp/hand_closing.h"
#include "grasp/hand_model.h"
#include "grasp/palm_candidates.h"
#include "grasp/wrench_space.h"
#include "kinematics/ik.h"
#include "kinematics/robot_profile.h"
#include "medial/candidates.h"
#include "planner/manipulability_cluster.h"
#include "planner/manipulability_opt.h"
#include "reach/reach_map.h"

namespace bigrasp {

/// The planner's arms IK: 300 iterations, random starts (the paper's restarts); and its wrench
/// test: epsilon without the hull volume.
inline IkOptions PlannerIkDefaults() {
  IkOptions o;
  o.max_iterations = 300;
  o.iterations_per_attempt = 60;
  o.use_start = false;  // every IK starts from random joint values (the paper's restarts)
  return o;
}
inline WrenchSpaceOptions PlannerWrenchDefaults() {
  WrenchSpaceOptions o;
  o.compute_volume = false;
  return o;
}

/// An aggregate (no constructor): the identity test counts its fields (pipeline/run_spec.h).
struct BimanualGrasp;

struct PlannerOptions {
  double standoff = 0.0;  ///< m, first back-off of the grasp frame from the approach point.
  double backoff_step = 0.005;  ///< m, further back-off while the open hand collides
  /// m: the open hand must also keep this distance from the object (OpenHandClearance), so that the
  /// arms' IK tolerance (0.1 mm, 1 mrad) and Algorithm 2's re-solves cannot make it touch.
  double open_hand_clearance = 0.001;
  /// Lines 10-11 (the closings, cached per candidate) come before the IK when neither hand has more
  /// usable candidates than this (docs/planner.md, "Order of the checks"): the same grasps, fewer IK
  /// solves. Above it the paper's order (IK, collision, closing) is kept.
  int closing_first_max_candidates = 500;
  /// m: a stored contact lies at most this far from the object surface and from the surface of its
  /// link posed by FK of the stored joints, or the grasp is dropped (AttemptStats::
  /// contact_off_surface); the independent re-check (query/recheck.h) allows 1 mm.
  double stored_contact_tolerance = 0.9e-3;
  int max_backoffs = 12;
  double roll = 0.0;      ///< rad, about the approach axis.
  int max_first_draws = 200;  ///< Line 1: draws of gc1 before the attempt gives up.
  int max_pairs = 2000;       ///< Lines 4-20: pairs tried per attempt before it gives up.
  bool use_reach_map = true;  ///< Line 3; without a map every candidate is kept.
  ReachQuery reach_query;
  IkOptions ik = PlannerIkDefaults();  ///< 14-DoF arms chain IK (random restarts).
  /// mu = 0.5, 8 cone edges by default. Line 12's force-closure test per hypothesis uses the
  /// expanding-polytope epsilon without the hull volume; compute_volume (false here) adds the
  /// qhull volume of each STORED grasp (7-50 ms each; the paper's quality is epsilon alone).
  WrenchSpaceOptions wrench = PlannerWrenchDefaults();
  ManipOptOptions manip;
  ClusterOptions cluster;
  /// The hands' surface sampling, the fast closing's sweeps and the object's closing scene (part of
  /// a run's identity: pipeline/run_spec.h).
  HandModelOptions hand_model;
  HandClosingOptions closing;
  ClosingObjectOptions closing_object;
  /// Palm-first placement of palm candidates (GraspCandidate::kPalm).
  PalmPlacementOptions palm;
  /// Optional constraint on the grasp's Center of Arms pose X_OC after Algorithm 2 (before the
  /// cluster): a grasp whose X_OC it rejects is dropped (AttemptStats::coa_rejected). `plan --rest`
  /// sets it to "the robot pose chain reaches X_OC with the object resting in pose k" (the paper's
  /// robot-pose reachability at planning time). Must be thread-safe and deterministic.
  std::function<bool(const Pose& X_OC)> accept_coa;
  /// Optional last test of a finished grasp (after the cluster and the contact check): a grasp it
  /// rejects is dropped (AttemptStats::physics_dropped) and the attempt tries its next pair.
  /// `plan --validate` sets it to "the physics check says it holds" (physics/grasp_physics.h; the
  /// run's "validate" key is its identity). Must be thread-safe and deterministic.
  std::function<bool(const BimanualGrasp& grasp)> accept_grasp;
};

/// The planner's open-hand placement (ComputeEEFPose's back-off ladder): frame(s) is the grasp
/// frame X_OG backed off by s (m) along the approach; s runs through o.standoff + i * o.backoff_step,
/// i = 0..o.max_backoffs, and the first frame where the open hand is free of the object (exact test,
/// plus containment in the closed mesh `inside`) and o.open_hand_clearance away from it wins. *X_OG
/// and *backoff get it; false (with the last frame tried) when none does. PlannerContext places every
/// candidate so; `robot check` places its test hands so.
template <typename Frame>
bool PlaceOpenHand(const HandModel& hand, const MeshCollider& collider, const RayScene& inside,
                   const OpenHandClearance& clearance, const PlannerOptions& o, Frame&& frame, Pose* X_OG,
                   double* backoff = nullptr);

/// Table I counters of one attempt. Times in seconds (steady clock), counts are exact.
struct AttemptStats {
  int first_draws = 0;         ///< gc1 draws (line 1)
  int reachable = 0;           ///< |GC2| after line 3
  int pairs = 0;               ///< bimanual candidates evaluated (lines 5-8)
  int ik_solved = 0;
  int hypotheses = 0;          ///< IK solved, collision free with open and with closed hands
  /// Pairs whose two hands both closed with >= 1 contact and whose closed hands do not touch each
  /// other (checked before the IK: the closings are cached per candidate).
  int both_hands_contact = 0;
  int closed_hands_collide = 0;  ///< pairs with contacts on both hands whose closed hands touch each other
  int closed_body_collide = 0;   ///< IK solutions free with open hands whose closed hands hit the body
  /// The order of the checks (PlannerOptions::closing_first_max_candidates): closings before the
  /// IK (hypotheses = IK solutions free with open and closed hands), or the paper's order
  /// (hypotheses = IK solutions free with open hands; both_hands_contact counts them after closing).
  bool closing_first = false;
  int optimise_reverted = 0;     ///< Algorithm 2 results dropped: the open hands collide there
  int coa_rejected = 0;          ///< force-closure grasps whose X_OC PlannerOptions::accept_coa rejected
  int physics_dropped = 0;       ///< finished grasps PlannerOptions::accept_grasp rejected (plan --validate)
  int force_closure = 0;
  int clusters = 0;            ///< Algorithm 2 + cluster computed
  int zero_volume = 0;         ///< clusters discarded
  /// Grasps dropped at the end because a contact lies more than stored_contact_tolerance off the
  /// object or off its link posed by FK of the final joints.
  int contact_off_surface = 0;
  double t_total = 0, t_ik = 0, t_collision = 0, t_close = 0, t_wrench = 0, t_optimize = 0,
         t_cluster = 0;
  int collision_checks = 0;
  void Add(const AttemptStats& o);
};

/// A valid bimanual grasp (Algorithm 1's return value) in the object frame O.
struct BimanualGrasp {
  uint64_t attempt = 0;
  int candidate_left = -1, candidate_right = -1;
  bool palm_left = false, palm_right = false;  ///< the hand's candidate is a palm candidate
  Pose X_OL, X_OR, X_OC;
  /// Robot configuration: arms as optimised by Algorithm 2, fingers closed on the object (each
  /// actuated finger joint at its own URDF joint value), every other joint at zero.
  VecX q_robot;
  /// The closed hands' <mimic> joints whose values differ from what q_robot gives them (adaptive
  /// closing decouples them from their master; RobotModel::ForwardKinematics(q_robot, overrides)).
  JointOverrides joint_overrides;
  /// Every hand joint of both closed hands by URDF name (rad or m), mimic joints included: what
  /// the database's `joints` JSON stores besides the arm joints.
  std::vector<std::pair<std::string, double>> hand_joints;
  std::vector<Contact> contacts;  ///< Both hands (Contact::hand 0 = left, 1 = right), frame O.
  WrenchSpaceResult wrench;
  ArmManipulability manip_before, manip;
  ManipulabilityCluster cluster;
};

struct AttemptResult {
  uint64_t attempt = 0;
  std::optional<BimanualGrasp> grasp;
  AttemptStats stats;
};

/// Centre of mass of a uniform solid (closed mesh: the signed-tetrahedra centroid, which also
/// handles inward-facing parts consistently when they are closed) or, for open meshes, of the
/// surface (area centroid). Frame of the mesh. Throws Error for a mesh without area.
Vec3 ObjectCenterOfMass(const TriangleMesh& mesh);

/// The object-independent part of a PlannerContext: the bimanual and base chains, both hand models
/// (HandModel::Build with `hand_model`: link meshes loaded and sampled) and the hand links'
/// collision geometry. About 0.2 s for ARMAR-III, so a library run builds it once
/// (pipeline::PlanSetup) and gives it to every object's context. Immutable; shared by threads.
class PlannerRobot {
 public:
  PlannerRobot(std::shared_ptr<const RobotProfile> profile, const HandModelOptions& hand_model);
  ~PlannerRobot();
  PlannerRobot(const PlannerRobot&) = delete;
  PlannerRobot& operator=(const PlannerRobot&) = delete;
  /// Whether a context for `profile` with `hand_model` may use this one (same profile object, same
  /// hand model options).
  bool Fits(const RobotProfile& profile, const HandModelOptions& hand_model) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<const Impl> impl_;
};

/// Everything the attempts share (immutable; safe to use from many threads). Built once per
/// (robot, object).
class PlannerContext {
 public:
  /// object_O: the object mesh in its frame O (after scaling). candidates: its single-hand
  /// candidates. arms_map may be null (then use_reach_map is ignored). Copies what it needs.
  /// robot: the robot's part built before (PlannerRobot), used when it Fits(profile,
  /// options.hand_model), else (or when null) built here; the results are the same either way.
  PlannerContext(std::shared_ptr<const RobotProfile> profile, const TriangleMesh& object_O,
                 std::vector<GraspCandidate> candidates, std::shared_ptr<const ReachMap> arms_map,
                 const PlannerOptions& options, std::shared_ptr<const PlannerRobot> robot = nullptr);
  ~PlannerContext();
  PlannerContext(const PlannerContext&) = delete;
  PlannerContext& operator=(const PlannerContext&) = delete;

  const RobotProfile& profile() const;
  const PlannerOptions& options() const;
  const std::vector<GraspCandidate>& candidates() const;
  /// X_OG per candidate for the left (0) or right (1) hand, backed off as described above.
  const std::vector<Pose>& candidate_frames(int hand) const;
  /// Whether the open hand is free of the object at candidate_frames(hand)[k].
  bool candidate_usable(int hand, int k) const;
  const Vec3& center_of_mass() const;  ///< c_O used for torques (volume centroid, else area)
  double torque_scale() const;          ///< rho = max distance from c_O to a mesh vertex
  const ReachMap* arms_map() const;
  /// The hand model of the left (0) or right (1) hand, as the planner closes it.
  const HandModel& hand(int h) const;
  /// Wall time of this context's construction by part (robot models, closing object, colliders,
  /// open-hand placement of every candidate, ...): the "context.*" phases of the setup profile.
  const PhaseTimes& setup_times() const;
  /// The object as the hands close on it (ray scene, feature points, distance bound).
  const ClosingObject& closing_object() const;
  /// The order of the checks every attempt on this object uses (AttemptStats::closing_first),
  /// known before the first attempt: a progress line printed before any attempt ends shows it.
  bool closing_first() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Per-thread scratch space of the attempts.
class PlannerWorkspace {
 public:
  explicit PlannerWorkspace(const PlannerContext& context);
  ~PlannerWorkspace();
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Lines 10-12 of Algorithm 1 for one candidate pair, exactly as RunAttempt computes them (the
/// same code): both hands closed at candidate_frames(0)[k_left] and candidate_frames(1)[k_right]
/// (the planner's back-off ladder), force closure and epsilon of the union of contacts about
/// center_of_mass() with torque_scale(). No IK or collision check of the arms. For `bigrasp grasp
/// try`, so that a candidate pair shows what `plan` computes for it. Throws Error for an index out
/// of range.
struct PairEvaluation {
  Pose X_OL, X_OR;
  bool usable[2] = {false, false};  ///< the open hand is free of the object at its frame
  ClosingResult closing[2];
  std::vector<Contact> contacts;    ///< both hands, Contact::hand 0 = left, 1 = right
  WrenchSpaceResult wrench;
};
PairEvaluation EvaluateCandidatePair(const PlannerContext& context, int k_left, int k_right,
                                     PlannerWorkspace& workspace);

/// Runs Algorithm 1 once. Deterministic in (context, seed, attempt).
AttemptResult RunAttempt(const PlannerContext& context, uint64_t seed, uint64_t attempt,
                         PlannerWorkspace& workspace);

/// A re-check of a planned grasp against the planner's own context (tests; the independent re-check
/// of stored rows is src/query/recheck.h, `bigrasp db recheck`):
/// collision of the robot at the grasp's arm configuration (open hands vs object, whole robot vs
/// itself), joint limits, both grasp frames where X_OL / X_OR say. Returns problems (empty = ok).
std::vector<std::string> CheckGraspConfiguration(const PlannerContext& context,
                                                 const BimanualGrasp& grasp);

/// Where an attempt without a grasp stopped in Algorithm 1's funnel (planner/progress.h,
/// AttemptStopStage): the first stage none of its candidate pairs passed.
/// In the order RunAttempt checks a pair: closing (lines 10-11, hoisted before the IK), IK, collision
/// (line 9 with open hands, then with the closed ones), force closure, cluster.
enum class FunnelStage {
  kPair,          ///< lines 1-3: no pair to try (no usable left-hand candidate, none reachable)
  kIk,            ///< line 8: no closed pair's IK solved
  kCollision,     ///< line 9: every IK solution collides (open hands, or closed hands vs the body)
  kClosing,       ///< lines 10-11: no pair closed with contacts on both hands and the hands apart
  kForceClosure,  ///< line 12: no hypothesis was force closure
  kCluster,       ///< lines 13-15: every force-closure grasp got a zero-volume cluster
  kRestReach,     ///< PlannerOptions::accept_coa (plan --rest): no Center of Arms pose the robot reaches
  kPhysics,       ///< PlannerOptions::accept_grasp (plan --validate): no finished grasp held in physics
};
inline constexpr int kFunnelStages = 8;

/// The per-object budget's defaults (docs/planner.md, "Budget", has the measurement behind them).
inline constexpr uint64_t kDefaultPatience = 100;
inline constexpr uint64_t kDefaultMaxAttempts = 1000000;

/// Live counters of a run, handed to RunOptions::on_progress. The funnel counts and grasps are
/// those of the attempts FINISHED so far in this call (in any order, also beyond the in-order
/// stop); streak and next_attempt are the in-order state.
struct RunProgress {
  double elapsed_s = 0;          ///< since RunPlanner started
  uint64_t first_attempt = 0;    ///< RunOptions::first_attempt
  uint64_t finished = 0;         ///< attempts finished in this call
  int running = 0;               ///< attempts being computed right now
  int grasps = 0;                ///< grasps among the finished attempts
  AttemptStats stats;            ///< summed over the finished attempts
  uint64_t next_attempt = 0;     ///< first attempt not yet reported in order
  uint64_t streak = 0;           ///< in-order attempts without a grasp right before next_attempt
};

/// Why RunPlanner returned.
enum class RunStop {
  kTarget,       ///< target_grasps grasps reported
  kPatience,     ///< `patience` attempts in a row without a grasp (the object's budget)
  kMaxAttempts,  ///< the hard cap: attempt index max_attempts reached
  kStopped,      ///< `stop` was set or on_attempt returned false
};

struct RunSummary;

struct RunOptions {
  uint64_t seed = 1;
  uint64_t first_attempt = 0;  ///< resume point
  /// Hard cap on the attempt INDEX: attempts >= max_attempts are never run (an absolute index, so
  /// that a resumed run stops exactly where an uninterrupted one does).
  uint64_t max_attempts = kDefaultMaxAttempts;
  /// Budget: stop after this many attempts in a row (in attempt order) without a grasp; 0 = no
  /// limit. Decided in attempt order, so the decision is the same whatever the thread count.
  uint64_t patience = kDefaultPatience;
  /// Attempts without a grasp right before first_attempt (a resumed run continues its streak;
  /// >= patience stops at once).
  uint64_t streak = 0;
  int target_grasps = 100;     ///< stop after this many valid grasps (in attempt order)
  int threads = 0;             ///< 0 = all cores
  /// Called in attempt order, from the calling thread, for every attempt up to the one that ends
  /// the run (target, budget). Return false to stop early.
  std::function<bool(const AttemptResult&)> on_attempt;
  /// Set from anywhere (a SIGINT handler): no further attempt starts; the run stops at the first
  /// attempt that did not run (kStopped). Attempts already running finish first.
  const std::atomic<bool>* stop = nullptr;
  /// Called from a reporter thread (NOT the calling thread) every progress_interval_s, also while
  /// no attempt finishes (one attempt can take seconds); never after RunPlanner returns.
  std::function<void(const RunProgress&)> on_progress;
  double progress_interval_s = 1.0;
  /// Called in attempt order from the calling thread, right after on_attempt, at most every
  /// checkpoint_interval_s, with the summary of the attempts reported so far (for a resumable
  /// record of the counters; tools/cmd_plan.cc writes it after the grasps before it).
  std::function<void(const RunSummary&)> on_checkpoint;
  double checkpoint_interval_s = 1.0;
};

struct RunSummary {
  int grasps = 0;
  uint64_t attempts = 0;        ///< attempts reported through on_attempt
  uint64_t next_attempt = 0;    ///< first attempt not reported
  uint64_t streak = 0;          ///< attempts without a grasp in a row before next_attempt
  AttemptStats stats;           ///< summed over reported attempts
  /// Reported attempts without a grasp by the stage they stopped at (index: FunnelStage).
  std::array<uint64_t, kFunnelStages> stopped_at{};
  double wall_seconds = 0;
  bool stopped = false;         ///< stop was set or on_attempt returned false
  RunStop stop = RunStop::kTarget;
};

/// Runs attempts first_attempt, first_attempt + 1, ... in parallel blocks (TBB, `threads`
/// workers) and reports them in attempt order, so the same seed gives the same grasps and the
/// same budget decision whatever the thread count. Stops at the first of: target_grasps grasps,
/// `patience` attempts in a row without one, attempt index max_attempts, `stop` / on_attempt.
/// (src/planner/run_planner.cc)
RunSummary RunPlanner(const PlannerContext& context, const RunOptions& options);

template <typename Frame>
bool PlaceOpenHand(const HandModel& hand, const MeshCollider& collider, const RayScene& inside,
                   const OpenHandClearance& clearance, const PlannerOptions& o, Frame&& frame, Pose* X_OG,
                   double* backoff) {
  for (int i = 0; i <= o.max_backoffs; ++i) {
    const double s = o.standoff + i * o.backoff_step;
    *X_OG = frame(s);
    if (backoff) *backoff = s;
    if (!HandCollidesOpen(hand, collider, *X_OG, &inside) && clearance.Clear(*X_OG, o.open_hand_clearance)) return true;
  }
  return false;
}

}  // namespace bigrasp
