// bigrasp plan: Algorithm 1 over many attempts into the grasp database; bigrasp render: pictures
// of planned grasps and clusters.
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/hash.h"
#include "core/version.h"
#include "db/grasp_db.h"
#include "db/grasp_writer.h"
#include "planner/object_setup.h"
#include "planner/planner.h"
#include "planner/progress.h"
#include "tools/render_grasps.h"
#include "reach/robot_maps.h"
#include "tools/commands.h"

namespace bigrasp::tools {
namespace {

// Exit status of a single-object plan that ends 'exhausted' (docs/planner.md, "Statuses").
constexpr int kExitExhausted = 4;

// Ctrl-C: the first SIGINT asks the plan to stop after the attempts that are running (objects end
// 'interrupted', resumable); the handler then resets itself, so a second Ctrl-C kills at once (the
// database stays consistent; a re-run resumes).
std::atomic<bool> g_interrupted{false};
bool g_quiet = false;
void OnSigint(int) {
  g_interrupted = true;
  if (!g_quiet) {
    static const char kMsg[] =
        "\nbigrasp: interrupted; stopping after the running attempts (Ctrl-C again to quit at once)\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, kMsg, sizeof(kMsg) - 1);
  }
}
void InstallSigint() {
  struct sigaction sa {};
  sa.sa_handler = OnSigint;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
}

struct PlanArgs {
  std::string robot, object, objects, db, arms_map, save_arms_map, optimizer = "nullspace", png, name;
  double scale = 1.0, standoff = 0.0, mu = 0.5;
  int grasps = 100, threads = 0, medial_samples = 0;
  uint64_t seed = 1, map_samples = 0, max_attempts = kDefaultMaxAttempts, patience = kDefaultPatience;
  bool no_reach = false, quiet = false, gws_volume = false;
  int debug_kill_after = 0;  // test hook: SIGKILL itself after this many grasps were handed to the writer
  int debug_interrupt_after = 0;  // test hook: SIGINT itself after this many grasps were handed to the writer
  double debug_checkpoint_interval = 1.0;  // test hook: seconds between checkpoints of the counters
};

nlohmann::json ParamsJson(const PlannerOptions& p, const ObjectSetupOptions& os,
                          const std::string& map_desc) {
  nlohmann::json j;
  j["mu"] = p.wrench.mu;
  j["cone_edges"] = p.wrench.cone_edges;
  j["gws_volume"] = p.wrench.compute_volume;
  j["standoff"] = p.standoff;
  j["backoff_step"] = p.backoff_step;
  j["open_hand_clearance"] = p.open_hand_clearance;
  j["max_backoffs"] = p.max_backoffs;
  j["roll"] = p.roll;
  j["max_first_draws"] = p.max_first_draws;
  j["max_pairs"] = p.max_pairs;
  j["use_reach_map"] = p.use_reach_map;
  j["reach_min_count"] = p.reach_query.min_count;
  j["reach_neighbours"] = p.reach_query.neighbours;
  j["arms_map"] = map_desc;
  j["ik"] = {{"tol_position", p.ik.tol_position}, {"tol_rotation", p.ik.tol_rotation},
             {"max_iterations", p.ik.max_iterations},
             {"iterations_per_attempt", p.ik.iterations_per_attempt}};
  j["optimizer"] = ManipOptimizerName(p.manip.optimizer);
  j["manip"] = {{"delta", p.manip.delta}, {"max_iterations", p.manip.max_iterations},
                {"step", p.manip.step}};
  j["cluster"] = {{"step_translation", p.cluster.step_translation},
                  {"max_translation", p.cluster.max_translation},
                  {"step_rotation", p.cluster.step_rotation},
                  {"max_rotation", p.cluster.max_rotation},
                  {"bisections", p.cluster.bisections}};
  j["medial"] = {{"num_samples", os.medial.num_samples}, {"seed", os.seed}};
  j["candidates"] = {{"min_object_angle_deg", os.candidates.min_object_angle_deg},
                     {"rho_axis", os.candidates.rho_axis},
                     {"rho_plane", os.candidates.rho_plane},
                     {"search_radius", os.candidates.search_radius},
                     {"axis_directions", os.candidates.axis_directions},
                     {"flipped", os.candidates.flipped}};
  return j;
}

db::GraspRecord ToRecord(const BimanualGrasp& g, const RobotProfile& profile, const Chain& arms,
                         int64_t run_id, int64_t object_id) {
  db::GraspRecord r;
  r.run_id = run_id;
  r.object_id = object_id;
  r.attempt = static_cast<int64_t>(g.attempt);
  r.X_OL = db::PoseRecord::FromPose(g.X_OL);
  r.X_OR = db::PoseRecord::FromPose(g.X_OR);
  r.X_OC = db::PoseRecord::FromPose(g.X_OC);
  const RobotModel& model = profile.model();
  for (int i = 0; i < arms.dof(); ++i) r.joints[arms.joint_names()[i]] = g.q_robot[arms.q_indices()[i]];
  // Fingers: every hand joint as closed (mimic joints included, so that FK of the stored joints
  // reproduces the contacts), and any profile finger joint that moves no hand link.
  for (Side s : {Side::kLeft, Side::kRight})
    for (const FingerSpec& f : profile.hand(s).fingers)
      for (size_t k = 0; k < f.joints.size(); ++k) r.joints[f.joints[k]] = g.q_robot[f.q_indices[k]];
  for (const auto& [name, value] : g.hand_joints) r.joints[name] = value;
  r.epsilon = g.wrench.epsilon;
  r.gws_volume = g.wrench.volume;
  r.manip_left = g.manip.left;
  r.manip_right = g.manip.right;
  r.cluster_volume = g.cluster.volume;
  for (int k = 0; k < 12; ++k) {
    // Stored as offsets: lower bounds negative.
    r.cluster_extents[k] = (k % 2 == 0) ? -g.cluster.extents[k] : g.cluster.extents[k];
  }
  r.left_candidate = g.candidate_left;
  r.right_candidate = g.candidate_right;
  for (const Contact& c : g.contacts) {
    db::ContactRecord cr;
    cr.hand = c.hand == 0 ? 'L' : 'R';
    cr.link = c.link >= 0 ? model.link(c.link).name : "";
    cr.p_OQ_O = c.p_O;
    cr.n_O = c.n_O;
    r.contacts.push_back(cr);
  }
  return r;
}

struct PlanSetup {
  std::shared_ptr<const RobotProfile> profile;
  PlannerOptions popt;
  ObjectSetupOptions oopt;
  std::shared_ptr<const ReachMap> map;
  std::string params;
};

struct LibraryEntry {
  std::string path, name;
  double scale = 1.0;
};

bool IsMeshFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const char* e : {".obj", ".stl", ".ply", ".off", ".dae", ".gltf", ".glb"})
    if (ext == e) return true;
  return false;
}

// A folder (every mesh file in it, sorted by name) or a JSON manifest:
// [{"path": "a.obj", "name": "a", "scale": 1.0}, ...] with paths relative to the manifest.
std::vector<LibraryEntry> ListLibrary(const std::string& where, double default_scale) {
  namespace fs = std::filesystem;
  std::vector<LibraryEntry> out;
  if (fs::is_directory(where)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(where))
      if (e.is_regular_file() && IsMeshFile(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) out.push_back({f.string(), FileStem(f.string()), default_scale});
  } else {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(ReadFile(where));
    } catch (const nlohmann::json::exception& e) {
      Fail("plan: object manifest '", where, "': not valid JSON (", e.what(), ")");
    }
    if (!j.is_array()) Fail("plan: object manifest '", where, "': expected a JSON array of {path, name, scale}");
    const fs::path dir = fs::path(where).parent_path();
    for (const auto& e : j) {
      if (!e.is_object() || !e.contains("path") || !e["path"].is_string())
        Fail("plan: object manifest '", where, "': every entry needs a string 'path'");
      LibraryEntry le;
      le.path = (dir / e["path"].get<std::string>()).string();
      le.name = e.value("name", FileStem(le.path));
      le.scale = e.value("scale", default_scale);
      if (!(le.scale > 0)) Fail("plan: object manifest '", where, "': scale of '", le.name, "' must be > 0");
      out.push_back(le);
    }
  }
  if (out.empty()) Fail("plan: '", where, "' lists no mesh files");
  return out;
}

// How a plan of one object ended (a broken input throws instead and ends 'failed'); kNotStarted:
// Ctrl-C came before the object was registered in the database.
enum class ObjectOutcome { kDone, kExhausted, kInterrupted, kNotStarted };

ObjectOutcome PlanObject(const PlanArgs& a, const PlanSetup& setup, const LibraryEntry& entry);

// The object's funnel so far, from its stored counters (run_object_stats columns and extra).
FunnelTotals StoredTotals(const db::RunObjectStats& s, const nlohmann::json& extra) {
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
  if (extra.contains("stopped_at") && extra["stopped_at"].is_object())
    for (int k = 0; k < kFunnelStages; ++k)
      t.stopped_at[k] = extra["stopped_at"].value(FunnelStageKey(static_cast<FunnelStage>(k)), uint64_t{0});
  return t;
}

// The stored counters after `sum` (one session, or its part up to a checkpoint) on top of `prev`.
// extra holds what resume needs: next_attempt and streak (attempts without a grasp right before
// it), and the funnel counts without a column of their own.
db::RunObjectStats StatsAfter(const db::RunObjectStats& prev, const RunSummary& sum, const PlanArgs& a,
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
  nlohmann::json extra = nlohmann::json::parse(prev.extra_json.empty() ? "{}" : prev.extra_json);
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
  extra["budget"] = {{"patience", a.patience}, {"max_attempts", a.max_attempts}};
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

int Plan(const PlanArgs& a) {
  auto profile = std::make_shared<const RobotProfile>(RobotProfile::Load(a.robot));
  if (a.grasps < 1) Fail("plan: --grasps must be >= 1 (got ", a.grasps, ")");
  if (!(a.scale > 0)) Fail("plan: --scale must be > 0 (got ", a.scale, ")");
  if (a.max_attempts < 1) Fail("plan: --max-attempts must be >= 1 (got ", a.max_attempts, ")");
  PlannerOptions popt;
  popt.standoff = a.standoff;
  popt.wrench.mu = a.mu;
  popt.wrench.compute_volume = a.gws_volume;
  popt.manip.optimizer = ParseManipOptimizer(a.optimizer);
  popt.use_reach_map = !a.no_reach;
  ObjectSetupOptions oopt;
  oopt.scale = a.scale;
  if (a.medial_samples > 0) oopt.medial.num_samples = a.medial_samples;
  if (a.object.empty() == a.objects.empty()) Fail("plan: give exactly one of --object MESH or --objects DIR_OR_MANIFEST");
  // Cheap input checks before minutes of map building.
  if (!a.object.empty() && !std::filesystem::is_regular_file(a.object))
    Fail("load mesh '", a.object, "': no such file");
  if (!a.objects.empty() && !std::filesystem::exists(a.objects))
    Fail("plan: object library '", a.objects, "': no such folder or manifest");
  if (!a.arms_map.empty() && !std::filesystem::is_regular_file(a.arms_map))
    Fail("load reach map '", a.arms_map, "': no such file");
  const std::vector<LibraryEntry> lib =
      a.objects.empty() ? std::vector<LibraryEntry>{} : ListLibrary(a.objects, a.scale);
  g_quiet = a.quiet;
  InstallSigint();

  std::shared_ptr<const ReachMap> map;
  std::string map_desc = "none";
  if (!a.no_reach) {
    if (!a.arms_map.empty()) {
      map = std::make_shared<const ReachMap>(LoadRobotReachMap(a.arms_map, *profile, ReachChainKind::kArms));
      map_desc = a.arms_map + " sha256:" + Sha256File(a.arms_map);
    } else {
      RobotReachOptions ro;
      ro.build.samples = a.map_samples > 0 ? a.map_samples : DefaultReachSettings(ReachChainKind::kArms).samples;
      ro.build.seed = a.seed;
      ro.build.threads = a.threads;
      if (!a.quiet) std::fprintf(stderr, "building the arms reachability map (%llu samples)...\n",
                                 static_cast<unsigned long long>(ro.build.samples));
      map = std::make_shared<const ReachMap>(BuildRobotReachMap(*profile, ReachChainKind::kArms, ro));
      if (!a.save_arms_map.empty()) map->Save(a.save_arms_map);
      map_desc = "built: samples " + std::to_string(ro.build.samples) + " seed " + std::to_string(a.seed);
    }
  }
  PlanSetup setup{profile, popt, oopt, map, ParamsJson(popt, oopt, map_desc).dump()};
  if (a.objects.empty()) {
    if (g_interrupted) {
      std::printf("plan: interrupted before planning %s\n", a.object.c_str());
      return 130;
    }
    switch (PlanObject(a, setup, LibraryEntry{a.object, a.name, a.scale})) {
      case ObjectOutcome::kDone: return 0;
      case ObjectOutcome::kExhausted: return kExitExhausted;
      case ObjectOutcome::kInterrupted:
      case ObjectOutcome::kNotStarted: return 130;
    }
    return 0;
  }
  int done = 0, exhausted = 0, failed = 0, interrupted = 0, not_started = 0;
  size_t i = 0;
  for (; i < lib.size() && !g_interrupted; ++i) {
    if (!a.quiet) std::fprintf(stderr, "[%zu/%zu] %s\n", i + 1, lib.size(), lib[i].name.c_str());
    try {
      switch (PlanObject(a, setup, lib[i])) {
        case ObjectOutcome::kDone: ++done; break;
        case ObjectOutcome::kExhausted: ++exhausted; break;
        case ObjectOutcome::kInterrupted: ++interrupted; break;
        case ObjectOutcome::kNotStarted: ++not_started; break;
      }
    } catch (const Error& e) {
      // A broken mesh is recorded with its error and the run goes on.
      ++failed;
      std::fprintf(stderr, "bigrasp: object '%s' skipped: %s\n", lib[i].name.c_str(), e.what());
      db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kCreate);
      db::ObjectRecord orec;
      orec.name = lib[i].name;
      orec.mesh_path = std::filesystem::absolute(lib[i].path).string();
      orec.scale = lib[i].scale;
      orec.status = db::ObjectStatus::kFailed;
      orec.error = e.what();
      const auto existing = gdb.FindObject(orec.name);
      const int64_t id = existing ? existing->id : gdb.UpsertObject(orec);
      gdb.SetObjectStatus(id, db::ObjectStatus::kFailed, e.what());
    }
  }
  std::printf("library %s: %zu objects: %d done, %d exhausted, %d failed, %d interrupted, %zu not started\n",
              a.objects.c_str(), lib.size(), done, exhausted, failed, interrupted, lib.size() - i + not_started);
  return g_interrupted ? 130 : 0;
}

ObjectOutcome PlanObject(const PlanArgs& a, const PlanSetup& setup, const LibraryEntry& entry) {
  const auto& profile = setup.profile;
  const PlannerOptions& popt = setup.popt;
  ObjectSetupOptions oopt = setup.oopt;
  oopt.scale = entry.scale;
  const auto& map = setup.map;
  const std::string& params = setup.params;
  const auto t0 = std::chrono::steady_clock::now();
  PreparedObject obj = PrepareObject(entry.path, *profile, oopt, entry.name);
  if (!a.quiet)
    std::fprintf(stderr, "object %s: %zu triangles, %zu medial spheres, %zu candidates (%d axis, %d rim), %.2f s\n",
                 obj.name.c_str(), obj.mesh.NumTriangles(), obj.medial.spheres.size(),
                 obj.candidates.size(), obj.candidate_stats.axis_candidates,
                 obj.candidate_stats.rim_candidates, obj.seconds);
  if (g_interrupted) return ObjectOutcome::kNotStarted;  // before the database is touched
  const bool enough_candidates = obj.candidates.size() >= 2;
  std::string no_candidates;
  if (!enough_candidates) {
    no_candidates = NoCandidatesReason(
        obj.candidates.size(), obj.candidate_stats, oopt.candidates.min_object_angle_deg,
        std::min(profile->hand(Side::kLeft).max_grasp_radius, profile->hand(Side::kRight).max_grasp_radius),
        oopt.candidates.min_neighbors);
  }

  PlannerContext context(profile, obj.mesh, obj.candidates, map, popt);

  // Database: robot, object, run (an identical earlier run is resumed from its counters).
  int64_t robot_id, object_id, run_id = 0;
  db::RunObjectStats prev;
  uint64_t first_attempt = 0, streak = 0;
  int64_t have = 0;  // grasps stored below first_attempt
  {
    db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kCreate);
    db::RobotRecord rr;
    rr.name = profile->name();
    rr.profile_sha256 = profile->profile_sha256();
    rr.urdf_sha256 = profile->urdf_sha256();
    rr.profile_json = nlohmann::json::parse(ReadFile(profile->profile_path())).dump();
    robot_id = gdb.UpsertRobot(rr);
    db::ObjectRecord orec;
    orec.name = obj.name;
    orec.mesh_path = std::filesystem::absolute(entry.path).string();
    orec.mesh_sha256 = obj.mesh_sha256;
    orec.scale = entry.scale;
    orec.p_OM_O = context.center_of_mass();
    orec.torque_scale = context.torque_scale();
    orec.status = db::ObjectStatus::kRunning;
    object_id = gdb.UpsertObject(orec);
    for (const db::RunRecord& r : gdb.ListRuns())
      if (r.robot_id == robot_id && r.seed == a.seed && r.params_json == params) run_id = r.id;
    if (run_id == 0) {
      db::RunRecord run;
      run.robot_id = robot_id;
      run.params_json = params;
      run.seed = a.seed;
      run.threads = a.threads;
      run_id = gdb.BeginRun(run);
    } else {
      for (const auto& s : gdb.ReadRunStats(run_id))
        if (s.object_id == object_id) prev = s;
      const nlohmann::json extra = nlohmann::json::parse(prev.extra_json.empty() ? "{}" : prev.extra_json);
      if (extra.contains("next_attempt") && extra.contains("streak")) {
        // The counters cover attempts [0, next_attempt) exactly (a checkpoint is written only after
        // the grasps before it); grasps a killed session stored beyond it are found again and
        // skipped by the database, so the counters stay exact.
        first_attempt = extra["next_attempt"].get<uint64_t>();
        streak = extra["streak"].get<uint64_t>();
      } else {  // counters from before schema 2 (no streak): continue after the last grasp
        const int64_t last = gdb.MaxAttempt(run_id, object_id);
        first_attempt = last >= 0 ? static_cast<uint64_t>(last) + 1 : 0;
      }
      db::GraspFilter f;
      f.run_id = run_id;
      f.object_id = object_id;
      f.attempt_below = static_cast<int64_t>(first_attempt);
      have = gdb.CountGrasps(f);
      if (!a.quiet && first_attempt > 0)
        std::fprintf(stderr,
                     "resuming run %lld: %lld grasps stored before attempt %llu, %llu attempts in a "
                     "row without a grasp before it\n",
                     static_cast<long long>(run_id), static_cast<long long>(have),
                     static_cast<unsigned long long>(first_attempt), static_cast<unsigned long long>(streak));
    }
    gdb.SetObjectStatus(object_id, db::ObjectStatus::kRunning);
  }

  // From here on the object is 'running': every way out sets its final status.
  auto set_failed = [&](const char* what) {
    try {
      db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadWrite);
      gdb.SetObjectStatus(object_id, db::ObjectStatus::kFailed, what);
    } catch (...) {
      // The original error is the one to report.
    }
  };
  const nlohmann::json prev_extra = nlohmann::json::parse(prev.extra_json.empty() ? "{}" : prev.extra_json);
  FunnelTotals totals = StoredTotals(prev, prev_extra);
  db::RunObjectStats stats = prev;
  stats.run_id = run_id;
  stats.object_id = object_id;
  RunSummary sum;
  sum.next_attempt = first_attempt;
  sum.streak = streak;
  ObjectOutcome outcome = ObjectOutcome::kDone;
  std::string reason;
  bool planned = false;
  try {
    if (!enough_candidates) {
      outcome = ObjectOutcome::kExhausted;
      reason = no_candidates;
      stats = StatsAfter(stats, sum, a, "no_candidates");
    } else if (have >= a.grasps) {
      if (!a.quiet) std::fprintf(stderr, "nothing to plan: %lld grasps stored\n", static_cast<long long>(have));
    } else {
      planned = true;
      const bool tty = isatty(STDERR_FILENO) != 0;
      db::GraspWriter writer(a.db);
      const Chain arms_chain = profile->ArmsChain();
      int queued = 0;
      RunOptions ro;
      ro.seed = a.seed;
      ro.first_attempt = first_attempt;
      ro.streak = streak;
      ro.patience = a.patience;
      ro.max_attempts = a.max_attempts;
      ro.target_grasps = a.grasps - static_cast<int>(have);
      ro.threads = a.threads;
      ro.stop = &g_interrupted;
      ro.checkpoint_interval_s = a.debug_checkpoint_interval;
      ro.on_attempt = [&](const AttemptResult& r) {
        if (r.grasp) {
          writer.Push(ToRecord(*r.grasp, *profile, arms_chain, run_id, object_id));
          ++queued;
          if (a.debug_kill_after > 0 && queued >= a.debug_kill_after) std::raise(SIGKILL);
          if (a.debug_interrupt_after > 0 && queued == a.debug_interrupt_after) std::raise(SIGINT);
        }
        return !g_interrupted.load();
      };
      // The counters up to here, written after the grasps queued before them: what a resume
      // after a kill starts from.
      ro.on_checkpoint = [&](const RunSummary& s) {
        writer.PushOp([row = StatsAfter(stats, s, a, "checkpoint")](db::GraspDb& gdb) { gdb.UpsertRunStats(row); });
      };
      if (!a.quiet) {
        ro.on_progress = [&](const RunProgress& p) {
          FunnelTotals t = totals;
          t.Add(p);
          const std::string line = FormatProgressLine(obj.name, t, p, a.grasps, a.patience);
          if (tty) {
            std::fprintf(stderr, "\r%s\033[K", line.c_str());
          } else {
            std::fprintf(stderr, "%s\n", line.c_str());
          }
          std::fflush(stderr);
        };
        std::fprintf(stderr, "planning %s: from attempt %llu, patience %llu, at most %llu attempts, %d threads\n",
                     obj.name.c_str(), static_cast<unsigned long long>(first_attempt),
                     static_cast<unsigned long long>(a.patience),
                     static_cast<unsigned long long>(a.max_attempts),
                     a.threads > 0 ? a.threads : static_cast<int>(std::thread::hardware_concurrency()));
        std::fflush(stderr);
      }
      sum = RunPlanner(context, ro);
      writer.Close();
      if (!a.quiet) {
        const AttemptStats& st = sum.stats;
        std::fprintf(stderr,
                     "%sattempts %llu: first draws %d, reachable %d, pairs %d, both hands closed %d (closed hands "
                     "touching %d), ik solved %d, collision-free hypotheses %d (closed hands hitting the body %d), "
                     "force closure %d, clusters %d "
                     "(zero volume %d); time ik %.2f s, collision %.2f s, close %.2f s, wrench %.2f s, "
                     "optimise %.2f s, cluster %.2f s, total %.2f s\n",
                     tty ? "\n" : "", static_cast<unsigned long long>(sum.attempts), st.first_draws,
                     st.reachable, st.pairs, st.both_hands_contact, st.closed_hands_collide, st.ik_solved,
                     st.hypotheses, st.closed_body_collide,
                     st.force_closure, st.clusters, st.zero_volume, st.t_ik, st.t_collision, st.t_close,
                     st.t_wrench, st.t_optimize, st.t_cluster, st.t_total);
      }
      stats = StatsAfter(stats, sum, a, StopKey(sum.stop));
      totals.Add(sum);
      switch (sum.stop) {
        case RunStop::kTarget: outcome = ObjectOutcome::kDone; break;
        case RunStop::kStopped: outcome = ObjectOutcome::kInterrupted; break;
        case RunStop::kPatience:
        case RunStop::kMaxAttempts:
          outcome = ObjectOutcome::kExhausted;
          reason = ExhaustedReason(totals, sum.stop, sum.streak, a.patience, a.max_attempts, a.grasps,
                                   CandidateUse::Of(context));
          break;
      }
    }
    db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadWrite);
    gdb.Transaction([&] {
      if (planned || !enough_candidates) gdb.UpsertRunStats(stats);
      switch (outcome) {
        case ObjectOutcome::kDone: gdb.SetObjectStatus(object_id, db::ObjectStatus::kDone); break;
        case ObjectOutcome::kExhausted: gdb.SetObjectStatus(object_id, db::ObjectStatus::kExhausted, reason); break;
        case ObjectOutcome::kInterrupted:
        case ObjectOutcome::kNotStarted:  // (returned before the database was touched)
          gdb.SetObjectStatus(object_id, db::ObjectStatus::kInterrupted);
          break;
      }
      gdb.FinishRun(run_id, nlohmann::json{{"grasps", have + sum.grasps}}.dump());
    });
  } catch (const std::exception& e) {
    set_failed(e.what());
    throw;
  }
  const int grasps = static_cast<int>(have) + sum.grasps;
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const char* how = outcome == ObjectOutcome::kDone ? "done" : outcome == ObjectOutcome::kExhausted ? "exhausted" : "interrupted";
  std::printf("planned %d grasps for %s into %s (run %lld) in %.1f s; %s%s%s\n", grasps, obj.name.c_str(),
              a.db.c_str(), static_cast<long long>(run_id), total_s, how, reason.empty() ? "" : ": ",
              reason.c_str());
  if (planned && stats.valid_grasps > 0) {
    std::printf("table I: %.2f ms per valid grasp (thread time), %.1f bimanual candidates and %.2f "
                "hypotheses per valid grasp; per hypothesis: cluster %.3f ms, wrench space %.3f ms; "
                "collision check %.3f ms\n",
                1e3 * stats.TimePerValidGrasp(), stats.CandidatesPerValidGrasp(),
                stats.HypothesesPerValidGrasp(), 1e3 * stats.ClusterTimePerHypothesis(),
                1e3 * stats.WrenchTimePerHypothesis(), 1e3 * stats.CollisionTimePerCheck());
  }
  if (!a.png.empty() && grasps > 0) {
    db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadOnly);
    RenderGraspsPng(gdb, obj.name, *profile, a.png, 4);
    std::printf("wrote %s\n", a.png.c_str());
  }
  return outcome;
}

struct RenderArgs {
  std::string db, png, object, robot;
  int grasps = 4;
};

// A count option: digits only (CLI11 would wrap "-5" into a huge unsigned value).
CLI::Validator WholeNumber() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos)
          return "expected a whole number >= 0, got '" + v + "'";
        return "";
      },
      "");
}

}  // namespace

void RegisterPlanCommands(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* plan = app.add_subcommand("plan", "Plan bimanual grasps (Algorithm 1) into a grasp database");
  plan->add_option("--robot", args->robot, "Robot profile (JSON)")->required()->check(CLI::ExistingFile);
  plan->add_option("--object", args->object, "Object mesh (OBJ, STL, PLY, OFF, DAE, glTF)");
  plan->add_option("--objects", args->objects, "Object library: a folder of meshes or a JSON manifest [{path, name, scale}]");
  plan->add_option("--grasps-per-object", args->grasps, "Valid bimanual grasps per object (same as --grasps)");
  plan->add_option("--name", args->name, "Object name in the database (default: file stem)");
  plan->add_option("--scale", args->scale, "Mesh scale to metres (after the file's unit)");
  plan->add_option("--grasps", args->grasps, "Valid bimanual grasps to plan");
  plan->add_option("--db", args->db, "Grasp database (created if missing)")->required();
  plan->add_option("--threads", args->threads, "Worker threads (0 = all cores)");
  plan->add_option("--seed", args->seed, "Run seed (same seed -> same database)");
  plan->add_option("--arms-map", args->arms_map, "Arms reachability map file (built if not given)");
  plan->add_option("--save-arms-map", args->save_arms_map, "Save the built arms map here");
  plan->add_option("--map-samples", args->map_samples, "Samples for a built arms map");
  plan->add_flag("--no-reach", args->no_reach, "Do not filter candidates by the arms map (line 3)");
  plan->add_option("--optimizer", args->optimizer, "Manipulability optimiser: nullspace (default) or paper (Algorithm 2 as written)");
  plan->add_option("--standoff", args->standoff, "First back-off of the grasp frame along the approach (m); then 5 mm steps while the open hand collides");
  plan->add_option("--mu", args->mu, "Friction coefficient");
  plan->add_flag("--gws-volume", args->gws_volume,
                 "Also store the grasp wrench space hull volume of each grasp (qhull, 7-50 ms per grasp; "
                 "stored as 0 otherwise)");
  plan->add_option("--medial-samples", args->medial_samples, "Surface samples for the medial axis");
  plan->add_option("--patience", args->patience,
                   "Per-object budget: stop after this many attempts in a row without a new grasp "
                   "(the object ends 'exhausted'); 0 = no limit")
      ->capture_default_str()
      ->check(WholeNumber());
  plan->add_option("--max-attempts", args->max_attempts,
                   "Hard cap per object: attempt indices from 0 up to this (ends 'exhausted')")
      ->capture_default_str()
      ->check(WholeNumber());
  plan->add_option("--png", args->png, "Also draw some planned grasps into this PNG");
  plan->add_flag("--quiet", args->quiet, "No progress lines");
  plan->add_option("--debug-kill-after", args->debug_kill_after,
                   "Testing: kill the process (SIGKILL) after this many new grasps were queued")->group("");
  plan->add_option("--debug-interrupt-after", args->debug_interrupt_after,
                   "Testing: send the process SIGINT after this many new grasps were queued")->group("");
  plan->add_option("--debug-checkpoint-interval", args->debug_checkpoint_interval,
                   "Testing: seconds between checkpoints of the counters (0 = after every attempt)")->group("");
  plan->callback([args] { SetAction([args] { return Plan(*args); }); });

  auto rargs = std::make_shared<RenderArgs>();
  CLI::App* render = app.add_subcommand("render", "Draw planned grasps and manipulability clusters from a grasp database");
  render->add_option("--db", rargs->db, "Grasp database")->required();
  render->add_option("--png", rargs->png, "Output PNG")->required();
  render->add_option("--object", rargs->object, "Object name (default: the first object)");
  render->add_option("--robot", rargs->robot, "Robot profile (default: the one stored in the database)");
  render->add_option("--grasps", rargs->grasps, "Grasps drawn with hands posed");
  render->callback([rargs] {
    SetAction([rargs] {
      db::GraspDb gdb = db::GraspDb::Open(rargs->db, db::OpenMode::kReadOnly);
      std::string object = rargs->object;
      if (object.empty()) {
        const auto objects = gdb.ListObjects();
        if (objects.empty()) Fail("render: database '", rargs->db, "' has no objects");
        object = objects.front().name;
      }
      if (rargs->robot.empty()) Fail("render: --robot PROFILE is required (the profile file of the run)");
      const RobotProfile profile = RobotProfile::Load(rargs->robot);
      RenderGraspsPng(gdb, object, profile, rargs->png, rargs->grasps);
      std::printf("wrote %s\n", rargs->png.c_str());
      return 0;
    });
  });
}

}  // namespace bigrasp::tools
