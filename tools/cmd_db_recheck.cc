// bigrasp db recheck DB --robot PROFILE [--object NAME]: the independent re-check of every stored
// grasp (query/recheck.h): joints and limits, tree FK against the stored frames, contacts on the
// object and on their links, epsilon recomputed with qhull, open- and closed-hand collisions.
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "core/error.h"
#include "db/grasp_db.h"
#include "core/strings.h"
#include "geometry/mesh_repair.h"
#include "query/recheck.h"
#include "tools/commands.h"

namespace bigrasp::tools {
namespace {

struct RecheckArgs {
  std::string db, robot, object;
  bool no_collisions = false;
};

int RunRecheck(const RecheckArgs& a) {
  const db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadOnly);
  const RobotProfile profile = RobotProfile::Load(a.robot);
  std::map<int64_t, std::string> run_params;
  for (const db::RunRecord& r : gdb.ListRuns()) run_params[r.id] = r.params_json;
  int64_t checked = 0, failed = 0;
  bool any_object = false;
  for (const db::ObjectRecord& obj : gdb.ListObjects()) {
    if (!a.object.empty() && obj.name != a.object) continue;
    any_object = true;
    const std::vector<db::GraspRecord> grasps = gdb.ReadGrasps(obj.id);
    if (grasps.empty()) continue;
    MeshLoadOptions lo;
    lo.scale = obj.scale;
    // The mesh as each run loaded it (its "mesh_repair"), once per distinct repair.
    std::map<std::string, TriangleMesh> meshes;
    auto mesh_for = [&](const MeshRepairOptions& r) -> const TriangleMesh& {
      const std::string key = StrPrintf("%d %.17g %d", r.orient ? 1 : 0, r.max_hole_area_fraction, r.max_hole_edges);
      auto it = meshes.find(key);
      if (it != meshes.end()) return it->second;
      try {
        return meshes.emplace(key, LoadRepairedMesh(obj.mesh_path, lo, r)).first->second;
      } catch (const Error& e) {
        Fail("db recheck: object '", obj.name, "': ", e.what(), " (the mesh path stored in '", a.db, "')");
      }
    };
    std::map<int64_t, std::unique_ptr<GraspRecheck>> by_run;
    int64_t object_failed = 0;
    for (const db::GraspRecord& g : grasps) {
      auto& rc = by_run[g.run_id];
      if (!rc) {
        RecheckOptions o = RecheckOptions::FromRunParams(run_params.count(g.run_id) ? run_params[g.run_id] : "{}");
        o.collisions = !a.no_collisions;
        rc = std::make_unique<GraspRecheck>(profile, mesh_for(o.mesh_repair), obj, o);
      }
      const std::vector<std::string> problems = rc->Check(g);
      ++checked;
      if (problems.empty()) continue;
      ++failed;
      ++object_failed;
      for (const std::string& p : problems)
        std::printf("%s: object '%s' grasp %lld (attempt %lld): %s\n", a.db.c_str(), obj.name.c_str(),
                    static_cast<long long>(g.id), static_cast<long long>(g.attempt), p.c_str());
    }
    std::printf("%s: object '%s': %lld of %zu grasps pass the re-check\n", a.db.c_str(), obj.name.c_str(),
                static_cast<long long>(grasps.size() - object_failed), grasps.size());
  }
  if (!a.object.empty() && !any_object) Fail("db recheck: '", a.db, "' has no object named '", a.object, "'");
  std::printf("%s: %lld of %lld grasps pass the re-check\n", a.db.c_str(), static_cast<long long>(checked - failed),
              static_cast<long long>(checked));
  return failed == 0 ? 0 : 1;
}

}  // namespace

void RegisterDbRecheckCommand(CLI::App& app) {
  CLI::App* db = app.get_subcommand("db");
  auto a = std::make_shared<RecheckArgs>();
  CLI::App* cmd = db->add_subcommand(
      "recheck", "Re-check every stored grasp from its row alone: joints and limits, FK vs the stored frames, contacts "
                 "on the object and on their links, epsilon (qhull), collisions; exits 1 if any fails");
  cmd->add_option("DB", a->db, "Grasp database file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", a->robot, "Robot profile the grasps were planned with")->required()->check(CLI::ExistingFile);
  cmd->add_option("--object", a->object, "Only this object (default: all)");
  cmd->add_flag("--no-collisions", a->no_collisions, "Skip the collision checks");
  cmd->callback([a] { SetAction([a] { return RunRecheck(*a); }); });
}

}  // namespace bigrasp::tools
