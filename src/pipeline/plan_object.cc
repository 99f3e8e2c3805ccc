#include "pipeline/plan_object.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_map>

#include "core/error.h"
#include "core/strings.h"
#include "core/hash.h"
#include "db/grasp_db.h"
#include "geometry/stable_poses.h"
#include "pipeline/convert.h"
#include "planner/object_setup.h"
#include "planner/planner.h"
#include "reach/robot_maps.h"
#ifdef BIGRASP_HAVE_MUJOCO
#include "physics/convex_pieces.h"
#include "physics/grasp_physics.h"
#include "physics/validate.h"
#endif

namespace bigrasp::pipeline {
namespace {

// The object's funnel so far, from its stored counters (run_object_stats columns and extra).
FunnelTotals StoredTotals(const db::RunObjectStats& s) {
  const nlohmann::json extra = ParseStatsExtra(s);
  FunnelTotals t;
  auto u = [&](const char* k) { return static_cast<uint64_t>(extra.value(k, 0.0)); };
  t.attempts = static_cast<uint64_t>(s.attempts);
  t.grasps = static_cast<uint64_t>(s.valid_grasps);
  t.reachable = u("reachable");
  t.pairs = static_cast<uint64_t>(s.bimanual_candidates);
  t.ik_solved = u("ik_solved");
  t.collision_free = static_cast<uint64_t>(s.bimanual_hypotheses);
  t.both_hands = u("both_hands_contact");
  t.closed_hands_collide = u("closed_hands_collide");
  t.closed_body_collide = u("closed_body_collide");
  t.closing_first = extra.value("closing_first", false);
  t.force_closure = u("force_closure");
  t.clusters = static_cast<uint64_t>(s.cluster_count);
  t.zero_volume = u("zero_volume_clusters");
  t.coa_rejected = u("coa_rejected");
  t.physics_dropped = u("physics_dropped");
  if (extra.contains("stopped_at") && extra["stopped_at"].is_object())
    for (int k = 0; k < kFunnelStages; ++k)
      t.stopped_at[k] = extra["stopped_at"].value(FunnelStageKey(static_cast<FunnelStage>(k)), uint64_t{0});
  return t;
}

// The stored counters after `sum` (one session, or its part up to a checkpoint) on top of `prev`.
// extra holds what resume needs: next_attempt and streak (attempts without a grasp right before
// it), and the funnel counts without a column of their own.
db::RunObjectStats StatsAfter(const db::RunObjectStats& prev, const RunSummary& sum, const RunSpec& spec,
                              const char* stop) {
  db::RunObjectStats stats = prev;
  const AttemptStats& st = sum.stats;
  stats.attempts += static_cast<int64_t>(sum.attempts);
  stats.valid_grasps += sum.grasps;
  stats.bimanual_candidates += st.pairs;
  stats.bimanual_hypotheses += st.hypotheses;
  stats.planning_time_s += st.t_total;
  stats.cluster_count += st.clusters;
  stats.cluster_time_s += st.t_cluster + st.t_optimize;
  // Force closure is evaluated for the hypotheses when the closings come first, else for those
  // whose hands then closed (PlannerOptions::closing_first_max_candidates).
  stats.wrench_count += st.closing_first ? st.hypotheses : st.both_hands_contact;
  stats.wrench_time_s += st.t_wrench;
  stats.collision_count += st.ik_solved;  // line-9 checks: the ones t_collision times
  stats.collision_time_s += st.t_collision;
  nlohmann::json extra = ParseStatsExtra(prev);
  auto addd = [&](const char* k, double v) { extra[k] = extra.value(k, 0.0) + v; };
  addd("ik_time_s", st.t_ik);
  addd("close_time_s", st.t_close);
  addd("optimize_time_s", st.t_optimize);
  addd("cluster_only_time_s", st.t_cluster);
  addd("reachable", st.reachable);
  addd("ik_solved", st.ik_solved);
  addd("both_hands_contact", st.both_hands_contact);
  addd("closed_hands_collide", st.closed_hands_collide);
  addd("closed_body_collide", st.closed_body_collide);
  addd("optimise_reverted", st.optimise_reverted);
  addd("force_closure", st.force_closure);
  addd("zero_volume_clusters", st.zero_volume);
  addd("coa_rejected", st.coa_rejected);
  addd("physics_dropped", st.physics_dropped);
  addd("contact_off_surface", st.contact_off_surface);
  if (sum.attempts > 0) extra["closing_first"] = st.closing_first;
  addd("wall_time_s", sum.wall_seconds);
  addd("collision_checks_all", st.collision_checks);  // incl. Algorithm 2 and cluster steps
  nlohmann::json& at = extra["stopped_at"];
  if (!at.is_object()) at = nlohmann::json::object();
  for (int k = 0; k < kFunnelStages; ++k) {
    const char* key = FunnelStageKey(static_cast<FunnelStage>(k));
    at[key] = at.value(key, uint64_t{0}) + sum.stopped_at[k];
  }
  extra["next_attempt"] = sum.next_attempt;
  extra["streak"] = sum.streak;
  extra["stop"] = stop;
  extra["budget"] = {{"patience", spec.patience}, {"max_attempts", spec.max_attempts}};
  stats.extra_json = extra.dump();
  return stats;
}

// extra.setup_s: the object's setup profile, phase -> wall seconds, summed over the sessions that
// set it up (a resumed object is set up again); extra.triangles: its repaired mesh's triangles.
db::RunObjectStats WithSetupTimes(db::RunObjectStats stats, const PhaseTimes& times, size_t triangles) {
  nlohmann::json extra = ParseStatsExtra(stats);
  extra["triangles"] = triangles;  // of the repaired mesh, for reading the profile
  nlohmann::json& at = extra["setup_s"];
  if (!at.is_object()) at = nlohmann::json::object();
  for (const auto& [name, s] : times.phases()) at[name] = at.value(name, 0.0) + s;
  stats.extra_json = extra.dump();
  return stats;
}

const char* StopKey(RunStop s) {
  switch (s) {
    case RunStop::kTarget: return "target";
    case RunStop::kPatience: return "patience";
    case RunStop::kMaxAttempts: return "max_attempts";
    case RunStop::kStopped: return "interrupted";
  }
  return "interrupted";
}

}  // namespace

PlanSetup MakePlanSetup(const RunSpec& spec_in, const PlanLog& log, std::shared_ptr<const ReachMap> prebuilt,
                        const std::atomic<bool>* stop) {
  PlanSetup setup;
  setup.spec = spec_in;
  RunSpec& spec = setup.spec;
  if (spec.grasps < 1) Fail("plan: --grasps must be >= 1 (got ", spec.grasps, ")");
  if (!(spec.object.scale > 0)) Fail("plan: --scale must be > 0 (got ", spec.object.scale, ")");
  if (spec.max_attempts < 1) Fail("plan: --max-attempts must be >= 1 (got ", spec.max_attempts, ")");
  if (!spec.arms_map.empty() && !std::filesystem::is_regular_file(spec.arms_map))
    Fail("load reach map '", spec.arms_map, "': no such file");
  const RestSpec& rest = spec.rest;
  if (rest.poses > 0 && rest.pose >= 0) Fail("plan: give --rest K or --rest-pose I, not both");
  if (rest.poses < 0) Fail("plan: --rest K must be >= 1 (got ", rest.poses, ")");
  if (rest.enabled()) {
    if (rest.base_map.empty())
      Fail("plan: --rest needs --base-map FILE, the robot pose chain's map (build it once: bigrasp reach build "
           "--robot ", spec.robot, " --chain base -o base.reach, ~10 s)");
    if (!std::filesystem::is_regular_file(rest.base_map)) Fail("load reach map '", rest.base_map, "': no such file");
    if (!std::isfinite(rest.h_min) || !std::isfinite(rest.h_max) || rest.h_min > rest.h_max)
      Fail("plan: --rest-height MIN:MAX needs finite MIN <= MAX in metres (got ", rest.h_min, ":", rest.h_max, ")");
    if (rest.poses > spec.grasps)
      Fail("plan: --rest ", rest.poses, " needs --grasps >= ", rest.poses, " (at least one grasp per resting pose)");
    if (spec.max_attempts >= kRestAttemptStride)
      Fail("plan: --max-attempts must be < 2^32 with --rest (each resting pose has its own attempt range)");
  }
  spec.planner.use_reach_map = spec.use_reach_map;
  spec.object.palm.mu = spec.planner.wrench.mu;  // the opposing walls' cone is the run's friction cone
  setup.profile = std::make_shared<const RobotProfile>(RobotProfile::Load(spec.robot));
  const RobotProfile& profile = *setup.profile;
  setup.planner_robot = std::make_shared<const PlannerRobot>(setup.profile, spec.planner.hand_model);
  if (rest.enabled()) {
    const ReachMap base = LoadRobotReachMap(rest.base_map, profile, ReachChainKind::kBase);
    spec.rest.base_map_sha256 = Sha256File(rest.base_map);
    const auto t = std::chrono::steady_clock::now();
    setup.rest_reach = std::make_shared<const RestReachMap>(base, rest.projection);
    log.Info(StrPrintf("rest: base map %s projected onto (height, up direction in C): %d of %d direction cells "
                       "reached, %.2f s; table heights %.3f..%.3f m",
                       rest.base_map.c_str(), setup.rest_reach->reached_sphere_cells(),
                       setup.rest_reach->num_sphere_cells(),
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(), rest.h_min,
                       rest.h_max));
  }
  std::string map_sha;
  if (spec.use_reach_map) {
    if (!spec.arms_map.empty()) {
      setup.arms_map = std::make_shared<const ReachMap>(LoadRobotReachMap(spec.arms_map, profile, ReachChainKind::kArms));
      map_sha = Sha256File(spec.arms_map);
    } else {
      if (spec.map_samples == 0) spec.map_samples = DefaultReachSettings(ReachChainKind::kArms).samples;
    }
    if (spec.arms_map.empty() && prebuilt) {
      setup.arms_map = std::move(prebuilt);
    } else if (spec.arms_map.empty()) {
      RobotReachOptions ro;
      ro.build.samples = spec.map_samples;
      ro.build.seed = spec.seed;
      ro.build.threads = spec.threads;
      if (stop) {
        // The build reports progress about every 0.5 s from one worker; an exception there cancels
        // the TBB loop and reaches the caller.
        ro.build.progress = [stop](uint64_t, uint64_t) {
          if (stop->load()) throw SetupInterrupted("plan: interrupted while building the arms reachability map");
        };
      }
      log.Info(StrPrintf("building the arms reachability map (%llu samples)...",
                      static_cast<unsigned long long>(ro.build.samples)));
      setup.arms_map = std::make_shared<const ReachMap>(BuildRobotReachMap(profile, ReachChainKind::kArms, ro));
      if (!spec.save_arms_map.empty()) setup.arms_map->Save(spec.save_arms_map);
    }
  }
  setup.params = CanonicalParams(spec, ArmsMapIdentity(spec, map_sha));
  setup.params_json = setup.params.dump();
  setup.params_sha256 = ParamsSha256(setup.params);
  setup.robot.name = profile.name();
  setup.robot.profile_sha256 = profile.profile_sha256();
  setup.robot.urdf_sha256 = profile.urdf_sha256();
  setup.robot.profile_json = nlohmann::json::parse(ReadFile(profile.profile_path())).dump();
  return setup;
}

namespace {

// plan --rest: the object's stable poses (on the planner's centre of mass), the poses planned
// (slots) and their grasp shares; popt->accept_coa tests the slot being planned (RunPlanner runs one
// slot at a time, so the slot switches between its calls, never during one). Empty without --rest.
struct RestPlan {
  bool on = false;  // spec.rest.enabled()
  std::vector<StablePose> stable;
  std::vector<int> slots, targets;
  std::shared_ptr<std::atomic<int>> slot = std::make_shared<std::atomic<int>>(0);
};

RestPlan PlanRestSlots(const PlanSetup& setup, const PreparedObject& obj, const PlanLog& log, PlannerOptions* popt) {
  const RunSpec& spec = setup.spec;
  RestPlan r;
  if (!spec.rest.enabled()) return r;
  r.on = true;
  if (!setup.rest_reach) Fail("plan: --rest: the base map was not projected (MakePlanSetup)");
  r.stable = ComputeStablePoses(obj.mesh, ObjectCenterOfMass(obj.mesh), spec.rest.stable);
  if (spec.rest.pose >= 0) {
    if (spec.rest.pose >= static_cast<int>(r.stable.size()))
      Fail("plan: --rest-pose ", spec.rest.pose, ": object '", obj.name, "' has ", r.stable.size(),
           " stable poses (0..", r.stable.size() - 1, ")");
    r.slots = {spec.rest.pose};
  } else {
    for (int k = 0; k < std::min<int>(spec.rest.poses, static_cast<int>(r.stable.size())); ++k) r.slots.push_back(k);
  }
  std::vector<double> p;
  for (const int k : r.slots) p.push_back(r.stable[k].probability);
  r.targets = SplitRestGrasps(spec.grasps, p);
  std::string line = StrPrintf("rest %s: %zu stable poses; planning", obj.name.c_str(), r.stable.size());
  for (size_t s = 0; s < r.slots.size(); ++s)
    line += StrPrintf("%s pose %d (%.1f %%, normal_O %+.2f %+.2f %+.2f): %d grasps", s ? ";" : "", r.slots[s],
                      100 * r.stable[r.slots[s]].probability, r.stable[r.slots[s]].n_O.x(),
                      r.stable[r.slots[s]].n_O.y(), r.stable[r.slots[s]].n_O.z(), r.targets[s]);
  log.Info(line);
  std::vector<Pose> X_SO;
  for (const int k : r.slots) X_SO.push_back(r.stable[k].X_SO);
  popt->accept_coa = [map = setup.rest_reach, X_SO, slot = r.slot, h_min = spec.rest.h_min,
                     h_max = spec.rest.h_max](const Pose& X_OC) {
    return map->Reachable(X_SO[slot->load(std::memory_order_relaxed)] * X_OC, h_min, h_max);
  };
  return r;
}

// plan --validate: the verdicts of accept_grasp by attempt (an attempt runs on one thread; attempts
// run in parallel), taken by the attempt's stored grasp (GraspRecord::physics).
class VerdictsByAttempt {
 public:
  void Put(uint64_t attempt, db::PhysicsRecord v) {
    std::lock_guard<std::mutex> lock(mu_);
    by_attempt_[attempt] = std::move(v);
  }
  std::optional<db::PhysicsRecord> Take(uint64_t attempt) {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = by_attempt_.find(attempt);
    if (it == by_attempt_.end()) return std::nullopt;
    db::PhysicsRecord v = std::move(it->second);
    by_attempt_.erase(it);
    return v;
  }

 private:
  std::mutex mu_;
  std::unordered_map<uint64_t, db::PhysicsRecord> by_attempt_;
};

// plan --validate: popt->accept_grasp = "holds in the physics check" (physics/grasp_physics.h), one
// MuJoCo model of this object (its convex pieces computed from the repaired mesh, as `validate`
// computes them from the mesh the run loaded: the same verdicts).
void SetPhysicsCheck(const PlanSetup& setup, const PreparedObject& obj, const PlanLog& log, PlannerOptions* popt,
                     const std::shared_ptr<VerdictsByAttempt>& verdicts) {
#ifdef BIGRASP_HAVE_MUJOCO
  const RunSpec& spec = setup.spec;
  const ConvexPieces pieces = ComputeConvexPieces(obj.mesh);
  db::ObjectRecord rec;
  rec.name = obj.name;
  rec.p_OM_O = ObjectCenterOfMass(obj.mesh);
  PhysicsModelOptions mo;
  mo.mu = spec.planner.wrench.mu;
  mo.mass = spec.validate.mass;
  mo.density = spec.validate.density;
  auto physics = std::make_shared<const GraspPhysics>(*setup.profile, obj.mesh, pieces, rec, mo,
                                                      PhysicsProtocol::Named(spec.validate.protocol));
  log.Info(StrPrintf("validate %s: %zu convex pieces in %.2f s, object %.3f kg; grasps that do not hold in "
                     "'%s' are dropped",
                     obj.name.c_str(), pieces.hulls_O.size(), pieces.seconds, physics->object_mass(),
                     spec.validate.protocol.c_str()));
  const std::string protocol = PhysicsProtocol::Named(spec.validate.protocol).name, params = physics->ParamsJson();
  popt->accept_grasp = [physics, verdicts, protocol, params, profile = setup.profile,
                        arms = setup.profile->ArmsChain()](const BimanualGrasp& g) {
    const PhysicsVerdict v = physics->Check(ToRecord(g, *profile, arms, 0, 0));
    // The attempt's last verdict is its stored grasp's: a grasp that does not hold ends no attempt.
    verdicts->Put(g.attempt, ToPhysicsRecord(v, 0, protocol, params));
    return v.holds;
  };
#else
  (void)setup;
  (void)obj;
  (void)log;
  (void)popt;
  (void)verdicts;
  Fail("plan --validate: this bigrasp was built without MuJoCo (BIGRASP_MUJOCO=OFF): install libmujoco-dev and "
       "libbullet-extras-dev (scripts/setup.sh installs them) and rebuild");
#endif
}

// The object's row, the run and its resting poses as Begin registers them.
ObjectBegin MakeBegin(const PlanSetup& setup, const LibraryEntry& entry, const PreparedObject& obj,
                      const std::string& mesh_sha256, const PlannerContext& context,
                      const std::vector<StablePose>& stable) {
  const RunSpec& spec = setup.spec;
  ObjectBegin begin;
  begin.robot = setup.robot;
  begin.object.name = obj.name;
  begin.object.mesh_path = std::filesystem::absolute(entry.path).string();
  begin.object.mesh_sha256 = mesh_sha256;
  begin.object.scale = entry.scale;
  begin.object.p_OM_O = context.center_of_mass();
  begin.object.torque_scale = context.torque_scale();
  begin.object.status = db::ObjectStatus::kRunning;
  begin.params_json = setup.params_json;
  begin.seed = spec.seed;
  begin.threads = spec.threads;
  for (size_t k = 0; k < stable.size(); ++k) {
    db::RestPoseRecord r;
    r.pose = static_cast<int64_t>(k);
    r.probability = std::clamp(stable[k].probability, 0.0, 1.0);
    r.X_SO = db::PoseRecord::FromPose(stable[k].X_SO);
    begin.rest_poses.push_back(r);
  }
  return begin;
}

// The stored status of an object that planned to its end.
db::ObjectStatus FinalStatus(const ObjectResult& res) {
  switch (res.outcome) {
    case ObjectOutcome::kDone: return db::ObjectStatus::kDone;
    case ObjectOutcome::kExhausted: return db::ObjectStatus::kExhausted;
    case ObjectOutcome::kInterrupted: return db::ObjectStatus::kInterrupted;
    case ObjectOutcome::kFailed:
    case ObjectOutcome::kNotStarted:  // a registered object is never "not started"; failures throw
      break;
  }
  BIGRASP_CHECK(false, "object ", res.name, " finished as '", ObjectOutcomeName(res.outcome), "'");
  return db::ObjectStatus::kFailed;
}

// The counters with the slot a --rest run is in (its resume point); unchanged without --rest.
db::RunObjectStats WithRestSlot(db::RunObjectStats st, const RestPlan& rest, int slot, int64_t grasps_before) {
  if (!rest.on) return st;
  nlohmann::json extra = ParseStatsExtra(st);
  extra["rest_slot"] = slot;
  extra["rest_pose"] = rest.slots[slot];
  extra["rest_grasps_before"] = grasps_before;
  st.extra_json = extra.dump();
  return st;
}

// One planner call's summary added to the session's.
void AddPart(const RunSummary& part, RunSummary* sum) {
  sum->grasps += part.grasps;
  sum->attempts += part.attempts;
  sum->next_attempt = part.next_attempt;
  sum->streak = part.streak;
  sum->stats.Add(part.stats);
  for (int k = 0; k < kFunnelStages; ++k) sum->stopped_at[k] += part.stopped_at[k];
  sum->wall_seconds += part.wall_seconds;
  sum->stopped = part.stopped;
  sum->stop = part.stop;
}

void LogAttempts(const PlanLog& log, const RunSummary& part) {
  const AttemptStats& st = part.stats;
  log.Info(StrPrintf("attempts %llu: first draws %d, reachable %d, pairs %d, both hands closed %d (closed hands "
                     "touching %d), ik solved %d, collision-free hypotheses %d (closed hands hitting the body %d), "
                     "force closure %d, robot pose unreachable at rest %d, clusters %d (zero volume %d); time ik "
                     "%.2f s, collision %.2f s, close %.2f s, wrench %.2f s, optimise %.2f s, cluster %.2f s, "
                     "total %.2f s",
                     static_cast<unsigned long long>(part.attempts), st.first_draws, st.reachable, st.pairs,
                     st.both_hands_contact, st.closed_hands_collide, st.ik_solved, st.hypotheses,
                     st.closed_body_collide, st.force_closure, st.coa_rejected, st.clusters, st.zero_volume,
                     st.t_ik, st.t_collision, st.t_close, st.t_wrench, st.t_optimize, st.t_cluster, st.t_total) +
           (st.physics_dropped > 0 ? StrPrintf("; %d finished grasps did not hold in physics (--validate)", st.physics_dropped)
                                   : std::string()));
}

// What planning one registered object needs: its setup, where its grasps go, where it resumes.
struct ObjectPlan {
  const PlanSetup& setup;
  const PreparedObject& obj;
  const RestPlan& rest;
  const PlannerContext& context;
  GraspSink& sink;
  const PlanLog& log;
  const std::atomic<bool>* stop;
  const PlanHooks& hooks;
  const ResumeState& rs;
  VerdictsByAttempt* verdicts;  ///< plan --validate: the physics verdicts by attempt (else null)
};

// The attempt streams of a registered object with grasps left to plan: one without --rest; with it
// one per planned resting pose (slot s: attempts from s * kRestAttemptStride), planned in slot
// order. A resumed run finds its slot from the stored next_attempt; the grasps of the slots before
// it are in extra.rest_grasps_before. Sets res->outcome (kDone, kExhausted with its reason,
// kInterrupted) and res->session; *stats and fin->stats follow every planner call.
void PlanSlots(const ObjectPlan& p, ObjectResult* res, db::RunObjectStats* stats, ObjectFinish* fin) {
  const RunSpec& spec = p.setup.spec;
  const auto& profile = p.setup.profile;
  const ResumeState& rs = p.rs;
  const bool rest_on = p.rest.on;
  const Chain arms_chain = profile->ArmsChain();
  FunnelTotals totals = StoredTotals(rs.prev);
  int queued = 0;
  const int slots = rest_on ? static_cast<int>(p.rest.slots.size()) : 1;
  int slot = rest_on ? static_cast<int>(rs.first_attempt / kRestAttemptStride) : 0;
  int64_t before = rest_on && slot > 0 ? rs.rest_grasps_before : 0;
  uint64_t first = rs.first_attempt, streak = rs.streak;
  const int resume_slot = slot;
  std::vector<std::string> exhausted;
  res->outcome = ObjectOutcome::kDone;
  for (; slot < slots; ++slot) {
    const uint64_t base = rest_on ? static_cast<uint64_t>(slot) * kRestAttemptStride : 0;
    if (first < base) {  // a slot not begun yet: its own stream from its first attempt
      first = base;
      streak = 0;
    }
    // This slot's grasps stored before `first`: only the slot a resumed run stopped in has any
    // (later slots start fresh; grasps a killed session stored beyond its checkpoint are found
    // again and skipped by the database).
    const int64_t have = slot == resume_slot ? rs.have - before : 0;
    const int target = rest_on ? p.rest.targets[slot] : spec.grasps;
    if (have >= target) {
      before += have;
      continue;
    }
    std::string label = p.obj.name;
    if (rest_on) {
      label += StrPrintf(" rest pose %d", p.rest.slots[slot]);
      p.rest.slot->store(slot);
    }
    RunOptions ro;
    ro.seed = ObjectSeed(spec.seed, p.obj.name);
    ro.first_attempt = first;
    ro.streak = streak;
    ro.patience = spec.patience;
    ro.max_attempts = base + spec.max_attempts;
    ro.target_grasps = target - static_cast<int>(have);
    ro.threads = spec.threads;
    ro.stop = p.stop;
    ro.checkpoint_interval_s = spec.checkpoint_interval_s;
    const std::optional<int64_t> rest_pose = rest_on ? std::optional<int64_t>(p.rest.slots[slot]) : std::nullopt;
    ro.on_attempt = [&](const AttemptResult& r) {
      if (r.grasp) {
        db::GraspRecord rec = ToRecord(*r.grasp, *profile, arms_chain, rs.run_id, rs.object_id);
        if (p.verdicts) rec.physics = p.verdicts->Take(r.grasp->attempt);  // stored with the grasp
        rec.rest_pose = rest_pose;
        p.sink.Push(std::move(rec));
        ++queued;
        if (p.hooks.on_grasp) p.hooks.on_grasp(queued);
      }
      return !(p.stop != nullptr && p.stop->load());
    };
    // The counters up to here, stored after the grasps pushed before them: what a resume after
    // a kill starts from.
    const db::RunObjectStats stats_before = *stats;
    ro.on_checkpoint = [&](const RunSummary& s) {
      p.sink.Checkpoint(WithRestSlot(StatsAfter(stats_before, s, spec, "checkpoint"), p.rest, slot, before));
    };
    if (p.log.progress || p.hooks.on_tick) {
      ro.on_progress = [&](const RunProgress& pr) {
        if (p.hooks.on_tick) p.hooks.on_tick();
        if (!p.log.progress) return;
        FunnelTotals t = totals;
        t.Add(pr);
        // The funnel's order from the context: before any attempt has ended (a slow first
        // attempt, or a sanitizer build) the totals do not know it yet.
        t.closing_first = p.context.closing_first();
        p.log.progress(FormatProgressLine(label, t, pr, spec.grasps, spec.patience));
      };
    }
    p.log.Info(StrPrintf("planning %s%s: from attempt %llu, patience %llu, at most %llu attempts, %d threads",
                         label.c_str(), rest_on ? StrPrintf(" (%d grasps)", target).c_str() : "",
                         static_cast<unsigned long long>(first), static_cast<unsigned long long>(spec.patience),
                         static_cast<unsigned long long>(spec.max_attempts),
                         spec.threads > 0 ? spec.threads : static_cast<int>(std::thread::hardware_concurrency())));
    const RunSummary part = RunPlanner(p.context, ro);
    LogAttempts(p.log, part);
    *stats = WithRestSlot(StatsAfter(*stats, part, spec, StopKey(part.stop)), p.rest, slot, before);
    fin->stats = *stats;
    totals.Add(part);
    AddPart(part, &res->session);
    first = part.next_attempt;
    streak = part.streak;
    before += have + part.grasps;
    if (part.stop == RunStop::kStopped) {
      res->outcome = ObjectOutcome::kInterrupted;
      break;
    }
    if (part.stop == RunStop::kPatience || part.stop == RunStop::kMaxAttempts) {
      // A pose whose budget ran out keeps its share unfilled; the next pose goes on.
      FunnelTotals pt;
      pt.Add(part);
      std::string why = ExhaustedReason(rest_on ? pt : totals, part.stop, part.streak, spec.patience,
                                        ro.max_attempts, target, CandidateUse::Of(p.context));
      exhausted.push_back(rest_on ? StrPrintf("rest pose %d: ", p.rest.slots[slot]) + why : why);
    }
  }
  if (res->outcome != ObjectOutcome::kInterrupted && !exhausted.empty()) {
    res->outcome = ObjectOutcome::kExhausted;
    for (const std::string& e : exhausted) res->reason += (res->reason.empty() ? "" : "; ") + e;
  }
}

}  // namespace

ObjectResult PlanObject(const PlanSetup& setup, const LibraryEntry& entry, GraspSink& sink,
                        const PlanLog& log, const std::atomic<bool>* stop, const PlanHooks& hooks) {
  const RunSpec& spec = setup.spec;
  const auto& profile = setup.profile;
  ObjectSetupOptions oopt = spec.object;
  oopt.scale = entry.scale;
  const auto t0 = std::chrono::steady_clock::now();
  auto stopped = [stop] { return stop != nullptr && stop->load(); };
  ObjectResult res;
  res.name = entry.name.empty() ? FileStem(entry.path) : entry.name;
  if (!std::filesystem::is_regular_file(entry.path)) Fail("load mesh '", entry.path, "': no such file");
  // Complete already (the same decision as MPI rank 0's): nothing to set up, nothing written.
  // The file's hash, once: the completeness test here and the object's row (MakeBegin).
  PhaseTimes setup_times;  // the object's setup profile (extra.setup_s)
  PhaseClock clock(&setup_times);
  const std::string mesh_sha256 = Sha256File(entry.path);
  clock.Lap("hash");
  if (const std::optional<int64_t> stored = sink.Complete({setup.robot, setup.params_json, spec.seed, res.name,
                                                           mesh_sha256, entry.scale, spec.grasps})) {
    log.Info(StrPrintf("object %s: complete (%lld grasps stored for this run): nothing to plan", res.name.c_str(),
                       static_cast<long long>(*stored)));
    res.outcome = ObjectOutcome::kDone;
    res.grasps = *stored;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }
  PreparedObject obj = PrepareObject(entry.path, *profile, oopt, res.name);
  clock = PhaseClock(&setup_times);  // PrepareObject's own phases instead
  setup_times.Merge(obj.times);
  res.name = obj.name;
  log.Info(StrPrintf("object %s: %zu triangles, %zu medial spheres, %zu candidates (%d axis, %d rim, %d shell rim, %d "
                     "palm), %.2f s",
                     obj.name.c_str(), obj.mesh.NumTriangles(), obj.medial.spheres.size(), obj.candidates.size(),
                     obj.candidate_stats.axis_candidates, obj.candidate_stats.rim_candidates,
                     obj.candidate_stats.shell_rim_candidates, obj.palm_stats.candidates, obj.times.Total()));
  if (obj.repair.triangles_reversed > 0 || obj.repair.holes > 0) {
    for (const std::string& line : obj.repair.Lines()) log.Info(StrPrintf("object %s: mesh %s", obj.name.c_str(), line.c_str()));
  }
  if (stopped()) {
    res.outcome = ObjectOutcome::kNotStarted;  // before anything is written
    return res;
  }
  const bool enough_candidates = obj.candidates.size() >= 2;
  std::string no_candidates;
  if (!enough_candidates) {
    no_candidates = NoCandidatesReason(
        obj.candidates.size(), obj.candidate_stats, oopt.candidates.min_object_angle_deg,
        std::min(profile->hand(Side::kLeft).max_grasp_radius, profile->hand(Side::kRight).max_grasp_radius),
        oopt.candidates.min_neighbors);
  }
  PlannerOptions popt = spec.planner;
  clock.Lap("log");
  const RestPlan rest = PlanRestSlots(setup, obj, log, &popt);
  clock.Lap("rest");
  std::shared_ptr<VerdictsByAttempt> verdicts;
  if (spec.validate.enabled) {
    verdicts = std::make_shared<VerdictsByAttempt>();
    SetPhysicsCheck(setup, obj, log, &popt, verdicts);
    clock.Lap("physics");
  }
  PlannerContext context(profile, obj.mesh, obj.candidates, setup.arms_map, popt, setup.planner_robot);
  clock = PhaseClock(&setup_times);
  setup_times.Merge(context.setup_times(), "context.");

  const ObjectBegin begin = MakeBegin(setup, entry, obj, mesh_sha256, context, rest.stable);
  // The storage under the database failed (disk full, file size limit): not this object's fault
  // and fatal for the run; the object stays 'running' (what was committed is kept, the same
  // command resumes it) and the error says so.
  auto storage_failed = [&](const db::StorageError& e) {
    return db::StorageError(StrPrintf("plan: %s; the grasps committed before are kept: free space and run the "
                                      "same command again to resume",
                                      e.what()));
  };
  ResumeState rs;
  try {
    rs = sink.Begin(begin);
  } catch (const db::StorageError& e) {
    throw storage_failed(e);
  }
  clock.Lap("begin");
  log.Info(StrPrintf("object %s: setup %.3f s: %s", res.name.c_str(), setup_times.Total(),
                     FormatPhaseTimes(setup_times).c_str()));
  res.run_id = rs.run_id;
  res.object_id = rs.object_id;
  if (rs.first_attempt > 0)
    log.Info(StrPrintf("resuming run %lld: %lld grasps stored before attempt %llu, %llu attempts in a row without a "
                    "grasp before it",
                    static_cast<long long>(rs.run_id), static_cast<long long>(rs.have),
                    static_cast<unsigned long long>(rs.first_attempt), static_cast<unsigned long long>(rs.streak)));

  // From here on the object is 'running': every way out sets its final status.
  try {
    db::RunObjectStats stats = WithSetupTimes(rs.prev, setup_times, obj.mesh.NumTriangles());
    stats.run_id = rs.run_id;
    stats.object_id = rs.object_id;
    RunSummary& sum = res.session;
    sum.next_attempt = rs.first_attempt;
    sum.streak = rs.streak;
    ObjectFinish fin;
    fin.run_id = rs.run_id;
    fin.object_id = rs.object_id;
    if (!enough_candidates) {
      res.outcome = ObjectOutcome::kExhausted;
      res.reason = no_candidates;
      stats = StatsAfter(stats, sum, spec, "no_candidates");
      fin.stats = stats;
    } else if (rs.have >= spec.grasps) {
      log.Info(StrPrintf("nothing to plan: %lld grasps stored", static_cast<long long>(rs.have)));
    } else {
      res.planned = true;
      PlanSlots(ObjectPlan{setup, obj, rest, context, sink, log, stop, hooks, rs, verdicts.get()}, &res, &stats, &fin);
    }
    // An object left open by the repair that ends exhausted says so: its holes may be why.
    if (res.outcome == ObjectOutcome::kExhausted && !obj.repair.open_reason.empty())
      res.reason += "; mesh " + obj.repair.open_reason;
    fin.status = FinalStatus(res);
    fin.reason = res.reason;
    sink.Finish(fin);
    res.stats = stats;
    res.grasps = rs.have + sum.grasps;
  } catch (const db::StorageError& e) {
    throw storage_failed(e);  // no 'failed' status: that write would fail too, and the object is fine
  } catch (const std::exception& e) {
    sink.Failed(begin.object, e.what());
    throw;
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::vector<int> SplitRestGrasps(int grasps, const std::vector<double>& probabilities) {
  const int k = static_cast<int>(probabilities.size());
  if (k < 1 || grasps < k) Fail("plan: --rest: ", grasps, " grasps cannot be split over ", k, " resting poses");
  double total = 0;
  for (const double p : probabilities) total += std::max(0.0, p);
  std::vector<int> out(static_cast<size_t>(k), 1);
  const int extra = grasps - k;
  std::vector<std::pair<double, int>> rem;
  int given = 0;
  for (int i = 0; i < k; ++i) {
    const double share = total > 0 ? extra * std::max(0.0, probabilities[i]) / total : double(extra) / k;
    const int whole = static_cast<int>(std::floor(share));
    out[i] += whole;
    given += whole;
    rem.push_back({-(share - whole), i});
  }
  std::sort(rem.begin(), rem.end());  // largest remainder first, then lower index
  for (int i = 0; given < extra; ++i, ++given) ++out[rem[static_cast<size_t>(i % k)].second];
  return out;
}

LibrarySummary PlanLibrary(const PlanSetup& setup, const std::vector<LibraryEntry>& entries, GraspSink& sink,
                           const PlanLog& log, const std::atomic<bool>* stop,
                           const std::function<void(const ObjectResult&)>& on_result, const PlanHooks& hooks) {
  LibrarySummary out;
  size_t i = 0;
  for (; i < entries.size() && !(stop != nullptr && stop->load()); ++i) {
    log.Info(StrPrintf("[%zu/%zu] %s", i + 1, entries.size(), entries[i].name.c_str()));
    try {
      ObjectResult r = PlanObject(setup, entries[i], sink, log, stop, hooks);
      switch (r.outcome) {
        case ObjectOutcome::kDone: ++out.done; break;
        case ObjectOutcome::kExhausted: ++out.exhausted; break;
        case ObjectOutcome::kInterrupted: ++out.interrupted; break;
        case ObjectOutcome::kNotStarted: ++out.not_started; break;
        case ObjectOutcome::kFailed: ++out.failed; break;
      }
      out.grasps += r.grasps;
      if (on_result) on_result(r);
      out.results.push_back(std::move(r));
    } catch (const db::StorageError&) {
      throw;  // the database cannot be written: every later object would fail the same way
    } catch (const Error& e) {
      // A broken mesh is recorded with its error and the run goes on.
      ++out.failed;
      log.Info(StrPrintf("bigrasp: object '%s' skipped: %s", entries[i].name.c_str(), e.what()));
      db::ObjectRecord o;
      o.name = entries[i].name;
      o.mesh_path = entries[i].path;
      o.scale = entries[i].scale;
      const std::string note = sink.Failed(o, e.what());
      if (!note.empty()) log.Info("bigrasp: " + note);
    }
  }
  out.not_started += static_cast<int>(entries.size() - i);
  return out;
}

std::string TableOneLine(const db::RunObjectStats& stats) {
  return StrPrintf("table I: %.2f ms per valid grasp (thread time), %.1f bimanual candidates and %.2f "
                "hypotheses per valid grasp; per hypothesis: cluster %.3f ms, wrench space %.3f ms; "
                "collision check %.3f ms",
                1e3 * stats.TimePerValidGrasp(), stats.CandidatesPerValidGrasp(), stats.HypothesesPerValidGrasp(),
                1e3 * stats.ClusterTimePerHypothesis(), 1e3 * stats.WrenchTimePerHypothesis(),
                1e3 * stats.CollisionTimePerCheck());
}

}  // namespace bigrasp::pipeline
