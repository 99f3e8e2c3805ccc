// bigrasp plan: Algorithm 1 over many attempts into the grasp database (the library run itself is
// pipeline/plan_object.h; this file parses options and prints); bigrasp render: pictures of
// planned grasps and clusters.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "geometry/mesh_io.h"
#include "pipeline/grasp_sink.h"
#include "pipeline/library.h"
#include "pipeline/plan_object.h"
#include "pipeline/run_spec.h"
#ifdef BIGRASP_HAVE_MPI
#include "pipeline/mpi_driver.h"
#endif
#include "tools/commands.h"
#include "tools/grasp_gltf.h"
#include "tools/render_grasps.h"

namespace bigrasp::tools {
namespace {

using pipeline::LibraryEntry;
using pipeline::ObjectOutcome;
using pipeline::ObjectResult;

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
  sigaction(SIGTERM, &sa, nullptr);  // batch schedulers stop jobs with SIGTERM first
}

struct PlanArgs {
  std::string robot, object, objects, db, arms_map, save_arms_map, optimizer = "nullspace", png, name, shard;
  double scale = 1.0, standoff = 0.0, mu = 0.5;
  int grasps = 100, threads = 0, medial_samples = 0;
  uint64_t max_triangles = MeshLoadOptions{}.max_triangles;
  uint64_t seed = 1, map_samples = 0, max_attempts = kDefaultMaxAttempts, patience = kDefaultPatience;
  bool no_reach = false, quiet = false, gws_volume = false, mpi = false, no_palm = false, validate = false;
  std::string validate_protocol = "dexgraspbench";
  double validate_mass = 0.0, validate_density = 200.0;
  bool no_mesh_repair = false;
  double max_hole_fraction = MeshRepairOptions{}.max_hole_area_fraction;
  double mpi_timeout = 60.0;
  int debug_hooks_rank = 1;  // test hook: with --mpi, the rank whose planning the debug hooks apply to
  int debug_kill_after = 0;  // test hook: SIGKILL itself after this many grasps were handed to the sink
  int debug_interrupt_after = 0;  // test hook: SIGINT itself after this many grasps were handed to the sink
  int debug_internal_error_after = 0;  // test hook: throw an InternalError (a bug) after this many grasps
  double debug_checkpoint_interval = 1.0;  // test hook: seconds between checkpoints of the counters
  size_t debug_commit_batch = 0;           // test hook: grasps per database transaction at most (0: default)
  int rest = 0, rest_pose = -1;           // plan --rest K / --rest-pose I (docs/planner.md, "Resting poses")
  std::string rest_height = "0.6:0.9", base_map;
};

// --rest-height MIN:MAX (metres): two numbers separated by ':'.
void ParseRestHeight(const std::string& v, pipeline::RestSpec* rest) {
  const size_t colon = v.find(':');
  char* end = nullptr;
  bool ok = colon != std::string::npos && colon > 0 && colon + 1 < v.size();
  if (ok) {
    const std::string a = v.substr(0, colon), b = v.substr(colon + 1);
    rest->h_min = std::strtod(a.c_str(), &end);
    ok = *end == '\0';
    rest->h_max = std::strtod(b.c_str(), &end);
    ok = ok && *end == '\0';
  }
  if (!ok) Fail("plan: --rest-height: expected MIN:MAX in metres (e.g. 0.6:0.9), got '", v, "'");
}

pipeline::RunSpec SpecOf(const PlanArgs& a) {
  pipeline::RunSpec spec;
  spec.robot = a.robot;
  spec.seed = a.seed;
  spec.grasps = a.grasps;
  spec.patience = a.patience;
  spec.max_attempts = a.max_attempts;
  spec.threads = a.threads;
  spec.checkpoint_interval_s = a.debug_checkpoint_interval;
  spec.use_reach_map = !a.no_reach;
  spec.arms_map = a.arms_map;
  spec.map_samples = a.map_samples;
  spec.save_arms_map = a.save_arms_map;
  spec.planner.standoff = a.standoff;
  spec.planner.wrench.mu = a.mu;
  spec.planner.wrench.compute_volume = a.gws_volume;
  spec.planner.manip.optimizer = ParseManipOptimizer(a.optimizer);
  spec.object.scale = a.scale;
  if (a.medial_samples > 0) spec.object.medial.num_samples = a.medial_samples;
  spec.object.max_triangles = a.max_triangles;
  spec.object.palm.enabled = !a.no_palm;
  if (!(a.max_hole_fraction >= 0 && a.max_hole_fraction <= 1))
    Fail("plan: --max-hole-fraction must be in [0, 1] (got ", a.max_hole_fraction, ")");
  spec.object.repair.orient = !a.no_mesh_repair;
  spec.object.repair.max_hole_area_fraction = a.no_mesh_repair ? 0.0 : a.max_hole_fraction;
  spec.validate.enabled = a.validate;
  spec.validate.protocol = a.validate_protocol;
  spec.validate.mass = a.validate_mass;
  spec.validate.density = a.validate_density;
  if (a.validate && !(a.validate_density > 0)) Fail("plan: --validate-density must be > 0");
  spec.rest.poses = a.rest;
  spec.rest.pose = a.rest_pose;
  spec.rest.base_map = a.base_map;
  ParseRestHeight(a.rest_height, &spec.rest);
  return spec;
}

// Messages to stderr; in a terminal the progress line is rewritten in place and the next message
// starts on a new line.
pipeline::PlanLog MakeLog(bool quiet) {
  pipeline::PlanLog log;
  if (quiet) return log;
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto pending = std::make_shared<bool>(false);
  log.info = [tty, pending](const std::string& line) {
    std::fprintf(stderr, "%s%s\n", *pending ? "\n" : "", line.c_str());
    *pending = false;
    std::fflush(stderr);
  };
  log.progress = [tty, pending](const std::string& line) {
    if (tty) {
      std::fprintf(stderr, "\r%s\033[K", line.c_str());
      *pending = true;
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  };
  return log;
}

pipeline::PlanHooks DebugHooks(const PlanArgs& a) {
  pipeline::PlanHooks hooks;
  if (a.debug_kill_after > 0 || a.debug_interrupt_after > 0 || a.debug_internal_error_after > 0) {
    hooks.on_grasp = [kill = a.debug_kill_after, intr = a.debug_interrupt_after,
                      bug = a.debug_internal_error_after](int queued) {
      if (kill > 0 && queued >= kill) std::raise(SIGKILL);
      if (intr > 0 && queued == intr) std::raise(SIGINT);
      if (bug > 0 && queued == bug) throw InternalError(StrCat("--debug-internal-error-after ", bug));
    };
  }
  return hooks;
}

void PrintObjectResult(const ObjectResult& r, const std::string& db) {
  std::printf("planned %lld grasps for %s into %s (run %lld) in %.1f s; %s%s%s\n", static_cast<long long>(r.grasps),
              r.name.c_str(), db.c_str(), static_cast<long long>(r.run_id), r.seconds,
              pipeline::ObjectOutcomeName(r.outcome), r.reason.empty() ? "" : ": ", r.reason.c_str());
  if (r.planned && r.stats.valid_grasps > 0) std::printf("%s\n", pipeline::TableOneLine(r.stats).c_str());
  std::fflush(stdout);
}

// The database writer's figures (stderr, not with --quiet): how long the commits took.
void PrintWriterStats(const db::GraspWriterStats& w, bool quiet) {
  if (quiet) return;
  std::fprintf(stderr, "database writer: %lld grasps in %lld transactions, %.3f s in commits, longest commit %.1f ms\n",
               static_cast<long long>(w.inserted), static_cast<long long>(w.transactions), w.busy_s,
               1e3 * w.max_commit_s);
}

int Plan(const PlanArgs& a) {
  const pipeline::RunSpec spec = SpecOf(a);
  if (a.object.empty() == a.objects.empty()) Fail("plan: give exactly one of --object MESH or --objects DIR_OR_MANIFEST");
  if (!a.shard.empty() && a.objects.empty()) Fail("plan: --shard K/N needs a library (--objects)");
  if (a.mpi && a.objects.empty()) Fail("plan: --mpi needs a library (--objects)");
  if (a.mpi && !a.shard.empty()) Fail("plan: give --mpi or --shard, not both");
  // Cheap input checks before minutes of map building.
  if (!a.object.empty() && !std::filesystem::is_regular_file(a.object))
    Fail("load mesh '", a.object, "': no such file");
  if (!a.objects.empty() && !std::filesystem::exists(a.objects))
    Fail("plan: object library '", a.objects, "': no such folder or manifest");
  if (!a.arms_map.empty() && !std::filesystem::is_regular_file(a.arms_map))
    Fail("load reach map '", a.arms_map, "': no such file");
  std::vector<LibraryEntry> lib =
      a.objects.empty() ? std::vector<LibraryEntry>{} : pipeline::ListLibrary(a.objects, a.scale);
  const pipeline::PlanLog log = MakeLog(a.quiet);
  if (!a.shard.empty()) {
    const pipeline::Shard shard = pipeline::Shard::Parse(a.shard);
    const size_t all = lib.size();
    lib = pipeline::ShardOf(lib, shard);
    log.Info("shard " + a.shard + ": " + std::to_string(lib.size()) + " of " + std::to_string(all) + " objects");
  }
  g_quiet = a.quiet;
  InstallSigint();
  if (a.mpi) {
#ifdef BIGRASP_HAVE_MPI
    pipeline::MpiPlanOptions mo;
    mo.db = a.db;
    mo.worker_timeout_s = a.mpi_timeout;
    mo.hooks = DebugHooks(a);
    mo.hooks_rank = a.debug_hooks_rank;
    return pipeline::RunMpiPlan(spec, lib, mo, log, &g_interrupted);
#else
    Fail("plan: --mpi: this bigrasp was built without MPI (install libopenmpi-dev and configure with "
         "-DBIGRASP_MPI=ON; or run shards: plan --shard K/N, then db merge)");
#endif
  }
  pipeline::PlanSetup setup;
  try {
    setup = pipeline::MakePlanSetup(spec, log, nullptr, &g_interrupted);
  } catch (const pipeline::SetupInterrupted& e) {
    std::printf("%s; nothing planned\n", e.what());
    return 130;
  }
  PrintWarnings(setup.profile->warnings());
  db::GraspWriterOptions writer_options;
  if (a.debug_commit_batch > 0) writer_options.max_batch = a.debug_commit_batch;
  pipeline::DbSink sink(a.db, writer_options);
  if (a.objects.empty()) {
    if (g_interrupted) {
      std::printf("plan: interrupted before planning %s\n", a.object.c_str());
      return 130;
    }
    const ObjectResult r = pipeline::PlanObject(setup, LibraryEntry{a.object, a.name, a.scale}, sink, log,
                                                &g_interrupted, DebugHooks(a));
    PrintWriterStats(sink.Close(), a.quiet);
    PrintObjectResult(r, a.db);
    if (!a.png.empty() && r.grasps > 0) {
      db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadOnly);
      RenderGraspsPng(gdb, r.name, *setup.profile, a.png, 4);
      std::printf("wrote %s\n", a.png.c_str());
    }
    switch (r.outcome) {
      case ObjectOutcome::kDone: return 0;
      case ObjectOutcome::kExhausted: return kExitExhausted;
      case ObjectOutcome::kFailed: return 1;
      case ObjectOutcome::kInterrupted:
      case ObjectOutcome::kNotStarted: return 130;
    }
    return 0;
  }
  const pipeline::LibrarySummary s = pipeline::PlanLibrary(
      setup, lib, sink, log, &g_interrupted, [&](const ObjectResult& r) { PrintObjectResult(r, a.db); },
      DebugHooks(a));
  PrintWriterStats(sink.Close(), a.quiet);
  std::printf("library %s%s: %zu objects: %d done, %d exhausted, %d failed, %d interrupted, %d not started\n",
              a.objects.c_str(), a.shard.empty() ? "" : (" shard " + a.shard).c_str(), lib.size(), s.done,
              s.exhausted, s.failed, s.interrupted, s.not_started);
  return g_interrupted ? 130 : 0;
}

struct RenderArgs {
  std::string db, png, gltf, object, robot, links = "arms";
  int grasps = 4, gltf_grasps = 0;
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
  plan->add_flag("--no-palm", args->no_palm,
                 "Only the paper's medial candidates: no palm candidates for parts too big for one hand");
  plan->add_flag("--no-mesh-repair", args->no_mesh_repair,
                 "Plan on the mesh as loaded: no outward orientation of inward-wound parts, no hole filling");
  plan->add_option("--max-hole-fraction", args->max_hole_fraction,
                   "Fill a mesh hole when its patch has at most this fraction of the mesh's area (0 = never)")
      ->capture_default_str();
  plan->add_option("--optimizer", args->optimizer, "Manipulability optimiser: nullspace (default) or paper (Algorithm 2 as written)");
  plan->add_option("--standoff", args->standoff, "First back-off of the grasp frame along the approach (m); then 5 mm steps while the open hand collides");
  plan->add_option("--mu", args->mu, "Friction coefficient");
  plan->add_flag("--gws-volume", args->gws_volume,
                 "Also store the grasp wrench space hull volume of each grasp (qhull, 7-50 ms per grasp; "
                 "stored as 0 otherwise)");
  plan->add_option("--medial-samples", args->medial_samples, "Surface samples for the medial axis");
  plan->add_option("--max-triangles", args->max_triangles,
                   "Refuse object meshes with more triangles (time and memory cap; decimate big scans)")
      ->capture_default_str();
  plan->add_option("--patience", args->patience,
                   "Per-object budget: stop after this many attempts in a row without a new grasp "
                   "(the object ends 'exhausted'); 0 = no limit")
      ->capture_default_str()
      ->check(WholeNumber());
  plan->add_option("--max-attempts", args->max_attempts,
                   "Hard cap per object: attempt indices from 0 up to this (ends 'exhausted')")
      ->capture_default_str()
      ->check(WholeNumber());
  plan->add_flag("--validate", args->validate,
                 "Store only grasps that hold in the physics check (MuJoCo, as 'bigrasp validate'; counted in the "
                 "funnel as 'physics')");
  plan->add_option("--validate-protocol", args->validate_protocol, "The check's protocol (default dexgraspbench)");
  plan->add_option("--validate-mass", args->validate_mass, "The object's mass in the check, kg (default: from its density)")
      ->check(CLI::PositiveNumber);
  plan->add_option("--validate-density", args->validate_density, "The object's density in the check, kg/m^3 (default 200)");
  plan->add_option("--rest", args->rest,
                   "Plan for the object resting on a table in each of its K most probable stable poses (the "
                   "grasps split by probability, at least 1 each); keep grasps the robot pose chain reaches there "
                   "(needs --base-map)");
  plan->add_option("--rest-pose", args->rest_pose,
                   "Like --rest, for stable pose I only (0 = the most probable; 'object poses MESH' lists them)");
  plan->add_option("--rest-height", args->rest_height, "Table heights MIN:MAX (m, robot base frame, z up) for --rest")
      ->capture_default_str();
  plan->add_option("--base-map", args->base_map,
                   "Base reachability map (reach build --chain base) that --rest tests the Center of Arms against");
  plan->add_option("--png", args->png, "Also draw some planned grasps into this PNG");
  plan->add_flag("--quiet", args->quiet, "No progress lines");
  plan->add_option("--shard", args->shard,
                   "Plan only shard K of N of the library (K/N, 1-based; a deterministic, cost-balanced "
                   "split), e.g. one Slurm array task each; join the shards' databases with 'db merge'");
  plan->add_flag("--mpi", args->mpi,
                 "Run under mpirun: rank 0 owns --db and hands objects to the other ranks "
                 "(docs/distributed.md)");
  plan->add_option("--mpi-timeout", args->mpi_timeout,
                   "With --mpi: seconds without a message from a busy worker before its object is re-queued")
      ->capture_default_str();
  plan->add_option("--debug-kill-after", args->debug_kill_after,
                   "Testing: kill the process (SIGKILL) after this many new grasps were queued")->group("");
  plan->add_option("--debug-interrupt-after", args->debug_interrupt_after,
                   "Testing: send the process SIGINT after this many new grasps were queued")->group("");
  plan->add_option("--debug-internal-error-after", args->debug_internal_error_after,
                   "Testing: throw an internal error (as a bug would) after this many new grasps were queued")
      ->group("");
  plan->add_option("--debug-hooks-rank", args->debug_hooks_rank,
                   "Testing: with --mpi, the worker rank the --debug-* hooks apply to")->group("");
  plan->add_option("--debug-checkpoint-interval", args->debug_checkpoint_interval,
                   "Testing: seconds between checkpoints of the counters (0 = after every attempt)")->group("");
  plan->add_option("--debug-commit-batch", args->debug_commit_batch,
                   "Testing: at most this many grasps per database transaction (the writer's group commit "
                   "otherwise batches by the planner's speed)")->group("")->check(CLI::PositiveNumber);
  plan->callback([args] { SetAction([args] { return Plan(*args); }); });

  auto rargs = std::make_shared<RenderArgs>();
  CLI::App* render = app.add_subcommand("render", "Draw planned grasps and manipulability clusters from a grasp database");
  render->add_option("--db", rargs->db, "Grasp database")->required();
  render->add_option("--png", rargs->png, "Output PNG");
  render->add_option("--gltf", rargs->gltf,
                     "Output glTF 2.0 binary (.glb): the object, and per grasp (group node 'grasp <id>') the posed "
                     "links and the contacts, in the object frame (docs/exports.md)");
  render->add_option("--links", rargs->links, "--gltf: hands, arms (arms and hands, default) or robot (every link)");
  render->add_option("--gltf-grasps", rargs->gltf_grasps, "--gltf: the best grasps by epsilon (0 = all, default)")
      ->check(CLI::NonNegativeNumber);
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
      if (rargs->png.empty() && rargs->gltf.empty()) Fail("render: give --png FILE and/or --gltf FILE.glb");
      GraspGltfOptions go;
      go.links = GltfLinksFromName(rargs->links);
      go.max_grasps = rargs->gltf_grasps;
      const RobotProfile profile = RobotProfile::Load(rargs->robot);
      if (!rargs->png.empty()) {
        RenderGraspsPng(gdb, object, profile, rargs->png, rargs->grasps);
        std::printf("wrote %s\n", rargs->png.c_str());
      }
      if (!rargs->gltf.empty()) {
        const GraspGltf g = BuildGraspGltf(gdb, object, profile, go);
        g.scene.WriteGlb(rargs->gltf);
        std::printf("wrote %s (%zu grasps, %d nodes)\n", rargs->gltf.c_str(), g.grasp_ids.size(), g.scene.num_nodes());
      }
      return 0;
    });
  });
}

}  // namespace bigrasp::tools
