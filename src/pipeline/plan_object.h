// Planning objects of a library run into a GraspSink: the layer above planner and db that the CLI
// (`bigrasp plan`), the MPI driver and the tests share. PlanObject registers the object (resuming
// an identical earlier run from its stored counters), runs the threaded planner (Algorithm 1 per
// attempt, in attempt order) with the object's own seed, hands grasps and checkpoints to the sink
// and ends the object 'done', 'exhausted', 'interrupted' or 'failed' (docs/planner.md, "Statuses").
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/records.h"
#include "kinematics/robot_profile.h"
#include "pipeline/grasp_sink.h"
#include "pipeline/outcome.h"
#include "pipeline/library.h"
#include "pipeline/run_spec.h"
#include "planner/progress.h"
#include "reach/reach_map.h"
#include "reach/rest_reach.h"

namespace bigrasp::pipeline {

/// Where a plan's messages go. Empty functions: quiet.
struct PlanLog {
  std::function<void(const std::string&)> info;      ///< one line (stderr in the CLI)
  std::function<void(const std::string&)> progress;  ///< a progress line (rewritten in a terminal)
  void Info(const std::string& line) const {
    if (info) info(line);
  }
};

/// A RunSpec made ready: the robot loaded, the arms map loaded or built, the canonical parameters.
struct PlanSetup {
  RunSpec spec;
  std::shared_ptr<const RobotProfile> profile;
  std::shared_ptr<const ReachMap> arms_map;  ///< null with use_reach_map = false
  nlohmann::json params;                     ///< CanonicalParams
  std::string params_json, params_sha256;
  db::RobotRecord robot;                     ///< the robot row (profile JSON, hashes)
  /// plan --rest: the base map projected onto (height, up direction in C), built once per run
  /// from spec.rest.base_map (reach/rest_reach.h); null without --rest.
  std::shared_ptr<const RestReachMap> rest_reach;
  /// The planner's robot part (chains, hand models, hand link geometry), built once and shared by
  /// every object's PlannerContext.
  std::shared_ptr<const PlannerRobot> planner_robot;
};

/// Checks the spec's values, loads the robot, (with --rest) loads spec.rest.base_map and projects
/// it (RestReachMap), loads spec.arms_map or builds the map (with
/// spec.threads, logged; `stop`: see SetupInterrupted) and saves it to spec.save_arms_map if given. `prebuilt`: the map the
/// build would give, built elsewhere (an MPI worker reads rank 0's); the run's identity stays that
/// of a built map. Throws Error.
PlanSetup MakePlanSetup(const RunSpec& spec, const PlanLog& log = {},
                        std::shared_ptr<const ReachMap> prebuilt = nullptr, const std::atomic<bool>* stop = nullptr);

/// MakePlanSetup stopped because *stop became true while it built the arms map (checked about
/// every 0.5 s of the build): nothing was written. Not an Error: the input was fine.
class SetupInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};


struct ObjectResult {
  ObjectOutcome outcome = ObjectOutcome::kDone;
  std::string name;
  std::string reason;            ///< of kExhausted
  int64_t run_id = 0, object_id = 0;
  int64_t grasps = 0;            ///< stored for (run, object) after this plan
  bool planned = false;          ///< the planner ran (false: nothing left to plan, or no candidates)
  db::RunObjectStats stats;      ///< the object's counters after this plan (all sessions)
  RunSummary session;            ///< this session's planner summary
  double seconds = 0;            ///< wall time of PlanObject (load, plan, write)
};

/// Test and driver hooks of PlanObject.
struct PlanHooks {
  /// After each grasp handed to the sink, with the number handed over in this call.
  std::function<void(int queued)> on_grasp;
  /// Called from the planning thread about once a second (RunOptions::on_progress), also while no
  /// attempt finishes: the MPI worker's heartbeat.
  std::function<void()> on_tick;
};

/// How `plan --rest` splits `grasps` over the resting poses planned (probabilities of those poses,
/// renormalised): 1 each, the rest G - K by largest remainder of (G - K) p_k (ties: lower index).
/// Sums to `grasps`; throws Error if grasps < probabilities.size().
std::vector<int> SplitRestGrasps(int grasps, const std::vector<double>& probabilities);

/// Plans `entry` into `sink` (see the file comment). With spec.rest enabled the object's stable
/// poses are stored with it and each planned pose k (slot s) gets its share of the grasps
/// (SplitRestGrasps) from its own attempt stream (attempts s * kRestAttemptStride + i), keeping only
/// grasps whose Center of Arms the robot reaches with the object resting in pose k
/// (PlannerOptions::accept_coa); each stored grasp names k (GraspRecord::rest_pose).
/// Throws Error for a broken input (mesh, ...);
/// once the object is registered, a failure is first recorded with sink.Failed. Stops early when
/// *stop becomes true (if given).
ObjectResult PlanObject(const PlanSetup& setup, const LibraryEntry& entry, GraspSink& sink,
                        const PlanLog& log = {}, const std::atomic<bool>* stop = nullptr,
                        const PlanHooks& hooks = {});

struct LibrarySummary {
  int done = 0, exhausted = 0, failed = 0, interrupted = 0, not_started = 0;
  int64_t grasps = 0;
  std::vector<ObjectResult> results;  ///< objects that were planned (not the failed ones)
};

/// PlanObject over `entries` in order; an object whose input is broken is recorded 'failed' (its
/// error logged) and the run goes on. Objects not reached because of *stop count as not started.
/// `on_result` (optional) sees each object's result as it ends.
LibrarySummary PlanLibrary(const PlanSetup& setup, const std::vector<LibraryEntry>& entries,
                           GraspSink& sink, const PlanLog& log = {}, const std::atomic<bool>* stop = nullptr,
                           const std::function<void(const ObjectResult&)>& on_result = {},
                           const PlanHooks& hooks = {});

/// The Table I line of an object's counters ("table I: 4.20 ms per valid grasp ...").
std::string TableOneLine(const db::RunObjectStats& stats);

}  // namespace bigrasp::pipeline
