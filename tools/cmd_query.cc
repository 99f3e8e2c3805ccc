// bigrasp query: the online phase (docs/query.md) - reachable stored grasps for an object pose,
// the whole-body solution of one of them (--solve), and platform placements (--base-placement).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "collision/scene_collision.h"
#include "core/error.h"
#include "core/hash.h"
#include "core/pose.h"
#include "core/strings.h"
#include "db/grasp_db.h"
#include "query/query.h"
#include "reach/robot_maps.h"
#include "tools/commands.h"
#include "tools/placement_png.h"

namespace bigrasp::tools {
namespace {

// Exit codes of `query` besides 0 and 1 (bad input, main.cc): 2 --solve not_reached, 5 --solve
// in_collision (its own code: 3 is main.cc's internal error), 4 --base-placement found no verified
// placement (docs/query.md, docs/errors.md).
constexpr int kExitNotReached = 2;
constexpr int kExitNoVerifiedPlacement = 4;
constexpr int kExitInCollision = 5;
// Placements verified by default: ~20 ms each on average, ~1 s at worst for 10 (3 failing grasps each;
// docs/query.md "Cost"), so the command stays interactive.
constexpr int kDefaultVerifyTop = 10;

struct QueryArgs {
  std::string db, object, object_pose, base_pose, base_map, robot, format = "table", png, object_mesh;
  double min_epsilon = std::nan("");
  bool holds = false;
  std::string holds_protocol = "dexgraspbench";
  int top = 10, probes = 45, yaws = 4, verify_top = -1, verify_grasps = 3;  // verify_top -1: unset (10)
  uint32_t min_count = 1;
  int64_t grasp = 0;
  double radius = 1.5, step = 0.05;
  double rest_tolerance_deg = 10.0;  // a resting pose matches when its support normal is this close to gravity
  bool solve = false, base_placement = false, free_xy = false, no_rtree = false, no_collision_check = false;
};

nlohmann::json PoseJson(const Pose& X) {
  const Vec3 p = X.translation(), rpy = RpyFromRotation(X.linear());
  return {{"xyz", {p.x(), p.y(), p.z()}}, {"rpy", {rpy.x(), rpy.y(), rpy.z()}}};
}

void PrintHits(const query::QueryResult& r, const QueryArgs& a, int probes) {
  if (a.format == "json") {
    nlohmann::json j;
    j["object"] = a.object;
    j["object_id"] = r.object_id;
    j["stats"] = {{"object_grasps", r.stats.object_grasps}, {"candidates", r.stats.candidates},
                  {"reachable", r.stats.reachable}, {"seconds", r.stats.seconds}};
    j["hits"] = nlohmann::json::array();
    for (size_t i = 0; i < r.hits.size(); ++i) {
      const query::QueryHit& h = r.hits[i];
      j["hits"].push_back({{"rank", i + 1}, {"grasp_id", h.grasp_id}, {"attempt", h.attempt},
                           {"score", h.score}, {"epsilon", h.epsilon}, {"manip_left", h.manip_left},
                           {"manip_right", h.manip_right}, {"cluster_volume", h.cluster_volume},
                           {"reachable_probes", h.reachable_probes}, {"probes", probes},
                           {"best_count", h.best_count}, {"X_BC", PoseJson(h.X_BC)}});
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  if (a.format == "csv") {
    std::printf("rank,grasp_id,attempt,score,epsilon,manip_left,manip_right,cluster_volume,"
                "reachable_probes,probes,best_count,coa_x,coa_y,coa_z\n");
    for (size_t i = 0; i < r.hits.size(); ++i) {
      const query::QueryHit& h = r.hits[i];
      const Vec3 p = h.X_BC.translation();
      std::printf("%zu,%lld,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%u,%.17g,%.17g,%.17g\n", i + 1,
                  static_cast<long long>(h.grasp_id), static_cast<long long>(h.attempt), h.score,
                  h.epsilon, h.manip_left, h.manip_right, h.cluster_volume, h.reachable_probes, probes,
                  h.best_count, p.x(), p.y(), p.z());
    }
    return;
  }
  std::printf("object %s: %lld grasps, %lld tested after the R*Tree box, %lld reachable (%.1f ms)\n",
              a.object.c_str(), static_cast<long long>(r.stats.object_grasps),
              static_cast<long long>(r.stats.candidates), static_cast<long long>(r.stats.reachable),
              1e3 * r.stats.seconds);
  std::printf("%4s %8s %8s %8s %9s %9s %9s %10s %7s %6s  %s\n", "rank", "grasp", "attempt", "score",
              "epsilon", "manip_l", "manip_r", "cluster_v", "probes", "count", "p_BC (m)");
  for (size_t i = 0; i < r.hits.size(); ++i) {
    const query::QueryHit& h = r.hits[i];
    const Vec3 p = h.X_BC.translation();
    std::printf("%4zu %8lld %8lld %8.4f %9.4g %9.4g %9.4g %10.3g %3d/%-3d %6u  %.3f %.3f %.3f\n", i + 1,
                static_cast<long long>(h.grasp_id), static_cast<long long>(h.attempt), h.score,
                h.epsilon, h.manip_left, h.manip_right, h.cluster_volume, h.reachable_probes, probes,
                h.best_count, p.x(), p.y(), p.z());
  }
}

std::string PairsText(const std::vector<SceneCollision::Pair>& pairs) {  // "a/b;c/d"
  std::string out;
  for (const auto& p : pairs) out += (out.empty() ? "" : ";") + p.a + "/" + p.b;
  return out;
}

nlohmann::json PairsJson(const std::vector<SceneCollision::Pair>& pairs) {
  nlohmann::json pj = nlohmann::json::array();
  for (const auto& p : pairs) pj.push_back({p.a, p.b});
  return pj;
}

// One verified placement: its outcome and every grasp tried there.
nlohmann::json CheckedJson(const query::Placement& p) {
  nlohmann::json attempts = nlohmann::json::array();
  for (const query::PlacementAttempt& t : p.attempts) {
    const query::WholeBodySolution& s = t.solution;
    attempts.push_back({{"grasp_id", t.grasp_id},
                        {"score", t.score},
                        {"status", query::SolveStatusName(s.status)},
                        {"pairs", PairsJson(s.collisions)},
                        {"starts_tried", s.starts_tried},
                        {"colliding_starts", s.colliding_starts},
                        {"errors", {{"left_position_m", s.left_position_error},
                                    {"right_position_m", s.right_position_error},
                                    {"left_rotation_rad", s.left_rotation_error},
                                    {"right_rotation_rad", s.right_rotation_error}}}});
  }
  nlohmann::json j = {{"x", p.x}, {"y", p.y}, {"yaw", p.yaw}, {"reachable_grasps", p.reachable_grasps},
                      {"status", query::SolveStatusName(p.status)}, {"seconds", p.verify_seconds},
                      {"attempts", attempts}};
  if (const query::PlacementAttempt* d = p.Decisive()) {
    j["grasp_id"] = d->grasp_id;
    if (p.status == query::SolveStatus::kSolved) j["joints"] = d->solution.joints;
  }
  return j;
}

// Exit codes of --base-placement: 0 at least one placement ranked (verified ones when
// --verify-top > 0), 4 none of the verified placements passed (kExitNoVerifiedPlacement).
int RunPlacement(const QueryArgs& a, const db::GraspDb& gdb, const RobotProfile& profile,
                 const ReachMap& map, const Pose& X_WO, const query::QueryOptions& qo,
                 const SceneCollision* collision) {
  query::PlacementOptions po;
  po.query = qo;
  po.query.probes = std::min(qo.probes, 13);
  po.radius = a.radius;
  po.step = a.step;
  po.yaws = a.yaws;
  po.top = a.top;
  po.verify_top = a.verify_top < 0 ? kDefaultVerifyTop : a.verify_top;
  po.grasps_per_placement = a.verify_grasps;
  const query::PlacementResult r = query::BasePlacement(gdb, profile, map, X_WO, po, collision);
  const bool verify = po.verify_top > 0;
  const char* check = !verify ? "unverified" : collision ? "checked" : "off";
  if (a.format == "json") {
    nlohmann::json j;
    j["object"] = a.object;
    j["grasps"] = r.grasps;
    j["reachable_somewhere"] = r.reachable_somewhere;
    j["scored_placements"] = r.scored_placements;
    j["seconds"] = r.seconds;
    j["verification"] = {{"verify_top", po.verify_top}, {"grasps_per_placement", po.grasps_per_placement},
                         {"collision_check", check}, {"solves", r.solves}, {"seconds", r.verify_seconds}};
    j["placements"] = nlohmann::json::array();
    for (const auto& p : r.ranked)
      j["placements"].push_back(verify ? CheckedJson(p)
                                       : nlohmann::json{{"x", p.x}, {"y", p.y}, {"yaw", p.yaw},
                                                        {"reachable_grasps", p.reachable_grasps},
                                                        {"status", "unverified"}});
    j["checked"] = nlohmann::json::array();
    for (const auto& p : r.checked) j["checked"].push_back(CheckedJson(p));
    std::cout << j.dump(2) << "\n";
  } else if (a.format == "csv") {
    if (!verify) {
      std::printf("rank,x,y,yaw,reachable_grasps\n");
      for (size_t i = 0; i < r.ranked.size(); ++i)
        std::printf("%zu,%.17g,%.17g,%.17g,%d\n", i + 1, r.ranked[i].x, r.ranked[i].y, r.ranked[i].yaw,
                    r.ranked[i].reachable_grasps);
    } else {
      // One row per verified placement in score order; rank = position among the passing ones.
      std::printf("score_rank,rank,x,y,yaw,reachable_grasps,status,grasp_id,grasps_tried,collisions\n");
      int rank = 0;
      for (size_t i = 0; i < r.checked.size(); ++i) {
        const query::Placement& p = r.checked[i];
        const query::PlacementAttempt* d = p.Decisive();
        const bool pass = p.status == query::SolveStatus::kSolved;
        std::printf("%zu,%s,%.17g,%.17g,%.17g,%d,%s,%lld,%zu,%s\n", i + 1,
                    pass ? std::to_string(++rank).c_str() : "", p.x, p.y, p.yaw, p.reachable_grasps,
                    query::SolveStatusName(p.status), static_cast<long long>(d ? d->grasp_id : 0),
                    p.attempts.size(), d ? PairsText(d->solution.collisions).c_str() : "");
      }
    }
  } else {
    std::printf("object %s: %lld grasps, %lld reachable from some platform x,y; grid %dx%d, step %.3f m, "
                "%d yaws (%.1f ms)\n",
                a.object.c_str(), static_cast<long long>(r.grasps), static_cast<long long>(r.reachable_somewhere),
                r.nx, r.ny, r.step, po.yaws, 1e3 * r.seconds);
    if (verify) {
      std::printf("verified the %zu best-scored of %lld placements (up to %d grasps each, collision check %s): "
                  "%d solves, %.1f ms\n",
                  r.checked.size(), static_cast<long long>(r.scored_placements), po.grasps_per_placement, check,
                  r.solves, 1e3 * r.verify_seconds);
      std::printf("%5s %8s %8s %8s %8s  %-12s %s\n", "score", "x (m)", "y (m)", "yaw", "grasps", "outcome",
                  "grasps tried: outcome [colliding pairs]");
      for (size_t i = 0; i < r.checked.size(); ++i) {
        const query::Placement& p = r.checked[i];
        std::string tried;
        for (const query::PlacementAttempt& t : p.attempts) {
          tried += (tried.empty() ? "" : ", ") + std::to_string(t.grasp_id) + ": " +
                   query::SolveStatusName(t.solution.status);
          if (!t.solution.collisions.empty()) tried += " [" + PairsText(t.solution.collisions) + "]";
        }
        std::printf("%5zu %8.3f %8.3f %8.3f %8d  %-12s %s\n", i + 1, p.x, p.y, p.yaw, p.reachable_grasps,
                    query::SolveStatusName(p.status), tried.c_str());
      }
      std::printf("verified ranking (solved, collision check %s):\n", check);
      std::printf("%4s %8s %8s %8s %8s %8s\n", "rank", "x (m)", "y (m)", "yaw", "grasps", "grasp");
      for (size_t i = 0; i < r.ranked.size(); ++i) {
        const query::PlacementAttempt* d = r.ranked[i].Decisive();
        std::printf("%4zu %8.3f %8.3f %8.3f %8d %8lld\n", i + 1, r.ranked[i].x, r.ranked[i].y, r.ranked[i].yaw,
                    r.ranked[i].reachable_grasps, static_cast<long long>(d ? d->grasp_id : 0));
      }
      if (r.ranked.empty()) std::printf("(none)\n");
    } else {
      std::printf("unverified ranking (--verify-top 0: map counts only, no whole-body solve):\n");
      std::printf("%4s %8s %8s %8s %8s\n", "rank", "x (m)", "y (m)", "yaw", "grasps");
      for (size_t i = 0; i < r.ranked.size(); ++i)
        std::printf("%4zu %8.3f %8.3f %8.3f %8d\n", i + 1, r.ranked[i].x, r.ranked[i].y, r.ranked[i].yaw,
                    r.ranked[i].reachable_grasps);
    }
  }
  if (!a.png.empty()) {
    WritePlacementPng(r, a.png);
    std::fprintf(stderr, "wrote %s\n", a.png.c_str());
  }
  if (verify && r.ranked.empty()) {
    std::fflush(stdout);  // the outcomes first, then the verdict
    if (r.checked.empty())
      std::fprintf(stderr, "bigrasp: query --base-placement: no placement reaches a grasp of '%s' (exit %d)\n",
                   a.object.c_str(), kExitNoVerifiedPlacement);
    else
      std::fprintf(stderr,
                   "bigrasp: query --base-placement: none of the %zu verified placements passed the whole-body "
                   "solve (exit %d; --verify-top K verifies more)\n",
                   r.checked.size(), kExitNoVerifiedPlacement);
    return kExitNoVerifiedPlacement;
  }
  return 0;
}

// Exit codes of --solve: 0 solved, 2 not_reached, 5 in_collision.
int RunSolve(const QueryArgs& a, const db::GraspDb& gdb, const RobotProfile& profile,
             const query::QueryResult& qr, const Pose& X_BO, const SceneCollision* collision) {
  int64_t id = a.grasp;
  if (id == 0) {
    if (qr.hits.empty()) Fail("query --solve: no reachable grasp of '", a.object, "' for this object pose");
    id = qr.hits.front().grasp_id;
  }
  const std::optional<db::GraspRecord> g = gdb.ReadGrasp(id);
  if (!g || g->object_id != qr.object_id)
    Fail("query --solve: no grasp ", id, " of object '", a.object, "' in '", a.db, "'");
  const query::WholeBodySolution s = query::SolveWholeBody(profile, *g, X_BO, query::SolveOptions{}, collision);
  const int exit_code = s.status == query::SolveStatus::kSolved        ? 0
                        : s.status == query::SolveStatus::kInCollision ? kExitInCollision
                                                                        : kExitNotReached;
  const std::string pairs = PairsText(s.collisions);
  const char* check = !collision ? "off" : s.collision_checked ? "checked" : "not_checked";
  if (a.format == "csv") {
    std::printf("grasp_id,status,collision_check,collisions,starts_tried,colliding_starts,stored_fingers,"
                "left_position_m,left_rotation_rad,right_position_m,right_rotation_rad,coa_shift_m,"
                "coa_shift_rad,rounds\n");
    std::printf("%lld,%s,%s,%s,%d,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n",
                static_cast<long long>(s.grasp_id), query::SolveStatusName(s.status), check, pairs.c_str(),
                s.starts_tried, s.colliding_starts, s.stored_fingers ? 1 : 0, s.left_position_error,
                s.left_rotation_error, s.right_position_error, s.right_rotation_error, s.coa_shift_position,
                s.coa_shift_rotation, s.rounds);
    return exit_code;
  }
  nlohmann::json j;
  j["grasp_id"] = s.grasp_id;
  j["status"] = query::SolveStatusName(s.status);
  j["joints"] = s.joints;
  j["errors"] = {{"left", {{"position_m", s.left_position_error}, {"rotation_rad", s.left_rotation_error}}},
                 {"right", {{"position_m", s.right_position_error}, {"rotation_rad", s.right_rotation_error}}}};
  j["coa_shift"] = {{"position_m", s.coa_shift_position}, {"rotation_rad", s.coa_shift_rotation}};
  j["rounds"] = s.rounds;
  j["collision"] = {{"check", check},
                    {"fingers", s.stored_fingers ? "stored_closed" : "open_not_in_record"},
                    {"pairs", PairsJson(s.collisions)},
                    {"starts_tried", s.starts_tried},
                    {"colliding_starts", s.colliding_starts}};
  std::cout << j.dump(2) << "\n";
  return exit_code;
}

int Query(const QueryArgs& a) {
  if (a.format != "table" && a.format != "json" && a.format != "csv")
    Fail("query: --format '", a.format, "'; expected table, json or csv");
  const std::vector<double> op = ParseNumbers("query", a.object_pose, 6, "--object-pose", "x y z roll pitch yaw");
  const Pose X_WO = PoseFromXyzRpy(Vec3(op[0], op[1], op[2]), Vec3(op[3], op[4], op[5]));
  Pose X_WB = Pose::Identity();
  if (!a.base_pose.empty()) {
    const std::vector<double> bp = ParseNumbers("query", a.base_pose, 3, "--base-pose", "x y yaw");
    X_WB = PoseFromXyzRpy(Vec3(bp[0], bp[1], 0), Vec3(0, 0, bp[2]));
  }
  const Pose X_BO = X_WB.inverse() * X_WO;
  // The collision scene serves --solve and the verification of --base-placement.
  const bool verify_placements = a.base_placement && a.verify_top != 0;
  if (!a.solve && !verify_placements && (!a.object_mesh.empty() || a.no_collision_check))
    Fail("query: --object-mesh and --no-collision-check need --solve or --base-placement with --verify-top > 0");
  if (!a.base_placement && (a.verify_top >= 0 || a.verify_grasps != 3))
    Fail("query: --verify-top and --verify-grasps need --base-placement");
  if (!a.object_mesh.empty() && a.no_collision_check)
    Fail("query: --object-mesh and --no-collision-check exclude each other");
  const RobotProfile profile = RobotProfile::Load(a.robot);
  PrintWarnings(profile.warnings());
  const ReachMap map = LoadRobotReachMap(a.base_map, profile, ReachChainKind::kBase);
  const db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadOnly);
  // --solve: the object mesh (database path or --object-mesh) before the query, so a missing file
  // fails fast with one line.
  std::unique_ptr<SceneCollision> collision;
  if ((a.solve || verify_placements) && !a.no_collision_check) {
    const std::optional<db::ObjectRecord> obj = gdb.FindObject(a.object);
    if (obj) {  // unknown object: RunQuery reports it
      const TriangleMesh mesh_O = query::LoadObjectMesh(*obj, a.object_mesh);
      if (!a.object_mesh.empty() && !obj->mesh_sha256.empty() &&
          Sha256File(a.object_mesh) != obj->mesh_sha256)
        std::fprintf(stderr,
                     "bigrasp: warning: --object-mesh '%s' differs from the mesh the database "
                     "records for '%s' (sha256)\n",
                     a.object_mesh.c_str(), a.object.c_str());
      collision = std::make_unique<SceneCollision>(profile, mesh_O);
    }
  }

  query::QueryOptions qo;
  qo.object = a.object;
  if (!std::isnan(a.min_epsilon)) qo.min_epsilon = a.min_epsilon;
  if (a.holds) qo.holds_protocol = a.holds_protocol;
  qo.top = a.top;
  qo.probes = a.probes;
  qo.min_count = a.min_count;
  qo.free_xy = a.free_xy;
  qo.use_rtree = !a.no_rtree;
  // Grasps planned with plan --rest: only those of the resting pose(s) the object pose shows (support
  // face down), plus grasps planned without one. No match: a line on stderr, then every grasp.
  const query::RestPoseSelection rest = query::SelectRestPoses(gdb, X_BO.linear(), a.rest_tolerance_deg * M_PI / 180, &qo);
  if (!rest.line.empty()) std::fprintf(stderr, "%s%s\n", rest.matched ? "query: " : "bigrasp: query: ", rest.line.c_str());
  if (a.base_placement) return RunPlacement(a, gdb, profile, map, X_WO, qo, collision.get());
  if (!a.png.empty()) Fail("query: --png needs --base-placement");
  const query::QueryResult r = query::RunQuery(gdb, profile, map, X_BO, qo);
  if (a.solve) {
    if (a.free_xy) Fail("query --solve: needs a fixed base (drop --free-xy; pick a pose with --base-placement)");
    return RunSolve(a, gdb, profile, r, X_BO, collision.get());
  }
  PrintHits(r, a, qo.probes);
  return 0;
}

}  // namespace

void RegisterQueryCommands(CLI::App& app) {
  auto a = std::make_shared<QueryArgs>();
  CLI::App* q = app.add_subcommand("query", "Reachable stored grasps for an object pose, whole-body solve, base placement (docs/query.md)");
  q->add_option("db", a->db, "Grasp database")->required();
  q->add_option("--object", a->object, "Object name in the database")->required();
  q->add_option("--object-pose", a->object_pose, "Object pose \"x y z roll pitch yaw\" (m, rad) in the base frame B, or in W with --base-pose / --base-placement")->required();
  q->add_option("--base-pose", a->base_pose, "Platform pose X_WB \"x y yaw\" (m, rad); then --object-pose is in W");
  q->add_option("--base-map", a->base_map, "Base reachability map (bigrasp reach build --chain base)")->required();
  q->add_option("--robot", a->robot, "Robot profile (JSON)")->required();
  q->add_option("--min-epsilon", a->min_epsilon, "Only grasps with epsilon >= E");
  q->add_flag("--holds", a->holds, "Only grasps that held in the physics check (bigrasp validate)");
  q->add_option("--holds-protocol", a->holds_protocol, "The physics protocol --holds reads (default dexgraspbench)");
  q->add_option("--top", a->top, "Hits (or placements) printed; 0 = all");
  q->add_option("--format", a->format, "table, json or csv");
  q->add_option("--rest-tolerance", a->rest_tolerance_deg,
                "deg: grasps planned with plan --rest are kept when their resting pose's support normal is within this "
                "of gravity in the object frame (no pose within it: all grasps, a line on stderr)")
      ->capture_default_str();
  q->add_option("--probes", a->probes, "Probe poses per grasp inside its manipulability cluster (>= 1; 13 = centre + axis ends)");
  q->add_option("--min-count", a->min_count, "Map count for a probe to be reachable");
  q->add_flag("--free-xy", a->free_xy, "Platform x, y free (reachable after moving the platform): ReachMap::CountFreeXY");
  q->add_flag("--no-rtree", a->no_rtree, "Scan every grasp instead of the R*Tree prefilter (reference)");
  q->add_flag("--solve", a->solve, "Whole-body configuration of the best (or --grasp) grasp, as JSON (csv with --format csv), checked for collisions (exit 0 solved, 2 not_reached, 5 in_collision)");
  q->add_option("--object-mesh", a->object_mesh, "Object mesh for the --solve collision check instead of the database's mesh path (scaled by the database's scale)");
  q->add_flag("--no-collision-check", a->no_collision_check, "--solve without the final collision check");
  q->add_option("--grasp", a->grasp, "Grasp id for --solve");
  q->add_flag("--base-placement", a->base_placement, "Rank platform poses (x, y, yaw) around the object (object pose in W)");
  q->add_option("--png", a->png, "Heat map of --base-placement");
  q->add_option("--radius", a->radius, "Half size of the placement grid (m)");
  q->add_option("--step", a->step, "Placement grid step (m)");
  q->add_option("--yaws", a->yaws, "Placement yaw values");
  q->add_option("--verify-top", a->verify_top,
                "--base-placement: verify the K best-scored placements (default 10) by the whole-body solve with its "
                "collision check and rank only those that pass (exit 4 if none does); 0 = unverified score ranking")
      ->check(CLI::NonNegativeNumber);
  q->add_option("--verify-grasps", a->verify_grasps,
                "--base-placement: grasps tried per verified placement, the best by query score there (default 3)")
      ->check(CLI::PositiveNumber);
  q->callback([a] { SetAction([a] { return Query(*a); }); });
}

}  // namespace bigrasp::tools
