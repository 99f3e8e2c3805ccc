// bigrasp validate DB --robot PROFILE [--object NAME] [--threads T] [--protocol NAME] [--force]:
// the physics check of every stored grasp in MuJoCo (physics/grasp_physics.h, docs/physics.md);
// verdicts go to the database's physics table. Grasps that already have a verdict under the
// protocol are skipped (a rerun changes nothing) unless --force.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/strings.h"
#include "db/grasp_db.h"
#include "geometry/mesh_repair.h"
#include "kinematics/robot_profile.h"
#include "query/recheck.h"
#include "tools/commands.h"
#ifdef BIGRASP_HAVE_MUJOCO
#include "grasp/hand_model.h"
#include "physics/validate.h"
#include "render/camera.h"
#include "render/draw2d.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"
#endif

namespace bigrasp::tools {
namespace {

struct ValidateArgs {
  std::string db, robot, object, protocol = "dexgraspbench", write_mjcf, filmstrip;
  int64_t grasp = 0;
  int threads = 0;
  int64_t limit = 0;
  bool force = false, verbose = false;
  double density = 200.0, mass = 0.0;
};

#ifdef BIGRASP_HAVE_MUJOCO
// One picture per recorded moment of grasp g's simulation (the open start, the closed hands, the push
// along its worst direction), rendered by the project's ray tracer from one camera, side by side.
void WriteFilmstrip(const GraspPhysics& physics, const TriangleMesh& mesh_O, const db::GraspRecord& g,
                    const std::string& png) {
  using render::Camera;
  using render::Image;
  using render::Scene;
  std::vector<PhysicsFrame> frames;
  const PhysicsVerdict v = physics.Check(g, &frames);
  const Vec3 hand_rgb[2] = {Vec3(0.35, 0.5, 0.85), Vec3(0.9, 0.55, 0.25)};
  auto scene_of = [&](const PhysicsFrame& f) {
    Scene sc;
    sc.AddMesh(mesh_O, f.X_O_object, Vec3(0.72, 0.72, 0.68));
    for (int h = 0; h < 2; ++h) sc.AddMesh(physics.hands()[h]->MeshInG(f.q_hand[h]), f.X_O_hand[h], hand_rgb[h]);
    return sc;
  };
  Eigen::AlignedBox3d bounds;
  for (const PhysicsFrame& f : frames) bounds.extend(scene_of(f).Bounds());
  const Camera cam = Camera::Fit(bounds, Vec3(-1.0, -0.7, -0.5), Vec3::UnitZ(), 360, 300);
  std::vector<Image> images;
  for (const PhysicsFrame& f : frames) {
    Image im = render::RenderScene(scene_of(f), cam);
    render::DrawText(&im, 6, 6, f.label, Vec3(0.1, 0.1, 0.1), 2);
    images.push_back(std::move(im));
  }
  Image strip = render::Tile(images, static_cast<int>(images.size()), 4);
  Image out(strip.width, strip.height + 54);
  out.Paste(strip, 0, 54);
  render::DrawText(&out, 6, 8,
           StrPrintf("grasp %lld: %s (worst slip %.1f mm, %.1f deg, %s)%s%s", static_cast<long long>(g.id),
                     v.holds ? "holds" : "does not hold", 1e3 * v.slip_m, v.slip_rad * 180.0 / M_PI,
                     v.worst_direction.c_str(), v.reason.empty() ? "" : "\n", v.reason.c_str()),
           Vec3(0.1, 0.1, 0.1), 2);
  render::WritePng(out, png);
  std::printf("filmstrip: grasp %lld %s; %zu frames written to %s\n", static_cast<long long>(g.id), v.holds ? "holds" : "does not hold", frames.size(), png.c_str());
}

int RunValidate(const ValidateArgs& a) {
  const PhysicsProtocol protocol = PhysicsProtocol::Named(a.protocol);
  if (!a.filmstrip.empty()) {
    if (a.grasp <= 0) Fail("validate: --filmstrip needs --grasp ID");
    const db::GraspDb probe = db::GraspDb::Open(a.db, db::OpenMode::kReadOnly);
    if (!probe.ReadGrasp(a.grasp)) Fail("validate: '", a.db, "' has no grasp ", a.grasp);
  }
  if (!(a.density > 0)) Fail("validate: --density must be > 0");
  db::GraspDb gdb = db::GraspDb::Open(a.db, db::OpenMode::kReadWrite);
  const RobotProfile profile = RobotProfile::Load(a.robot);
  const PhysicsHands hands = BuildPhysicsHands(profile);
  std::map<int64_t, std::string> run_params;
  for (const db::RunRecord& r : gdb.ListRuns()) run_params[r.id] = r.params_json;
  std::map<int64_t, bool> done;  // grasp ids with a verdict under the protocol
  for (const db::PhysicsRecord& p : gdb.ReadPhysics(std::nullopt, protocol.name)) done[p.grasp_id] = true;
  int64_t total_checked = 0, total_held = 0, total_skipped = 0;
  double total_sim = 0, total_wall = 0, total_check = 0;
  bool any_object = false;
  for (const db::ObjectRecord& obj : gdb.ListObjects()) {
    if (!a.object.empty() && obj.name != a.object) continue;
    any_object = true;
    std::vector<db::GraspRecord> grasps = gdb.ReadGrasps(obj.id);
    if (!a.filmstrip.empty()) {  // only the grasp to film, whatever verdicts exist
      std::vector<db::GraspRecord> one;
      for (db::GraspRecord& g : grasps)
        if (g.id == a.grasp) one.push_back(std::move(g));
      grasps = std::move(one);
      if (grasps.empty()) continue;
    }
    if (a.limit > 0 && static_cast<int64_t>(grasps.size()) > a.limit) grasps.resize(static_cast<size_t>(a.limit));
    std::map<int64_t, std::vector<db::GraspRecord>> by_run;
    for (db::GraspRecord& g : grasps) {
      if (!a.force && a.filmstrip.empty() && done.count(g.id)) {
        ++total_skipped;
        continue;
      }
      by_run[g.run_id].push_back(std::move(g));
    }
    int64_t checked = 0, held = 0, strict = 0, penetrating = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (auto& [run_id, todo] : by_run) {
      const std::string params = run_params.count(run_id) ? run_params[run_id] : "{}";
      const RecheckOptions ro = RecheckOptions::FromRunParams(params);
      MeshLoadOptions lo;
      lo.scale = obj.scale;
      TriangleMesh mesh;
      try {
        mesh = LoadRepairedMesh(obj.mesh_path, lo, ro.mesh_repair);
      } catch (const Error& e) {
        Fail("validate: object '", obj.name, "': ", e.what(), " (the mesh path stored in '", a.db, "')");
      }
      bool computed = false;
      const ConvexPieces pieces =
          CachedConvexPieces(&gdb, obj, mesh, ro.mesh_repair, ConvexPieceOptions{}, &computed);
      if (computed)
        std::printf("%s: object '%s': %zu convex pieces computed in %.2f s (cached in the database)\n", a.db.c_str(),
                    obj.name.c_str(), pieces.hulls_O.size(), pieces.seconds);
      PhysicsModelOptions mo;
      mo.mu = ro.mu;
      mo.density = a.density;
      mo.mass = a.mass;
      const GraspPhysics physics(profile, hands, mesh, pieces, obj, mo, protocol);
      if (!a.write_mjcf.empty()) {
        std::ofstream f(a.write_mjcf);
        f << physics.mjcf();
        if (!f) Fail("validate: cannot write '", a.write_mjcf, "'");
      }
      if (!a.filmstrip.empty()) {
        for (const db::GraspRecord& g : todo)
          if (g.id == a.grasp) WriteFilmstrip(physics, mesh, g, a.filmstrip);
        continue;
      }
      const std::string pj = physics.ParamsJson();
      // Chunks of 64 grasps: each chunk's verdicts are committed together (a killed run keeps them).
      for (size_t begin = 0; begin < todo.size(); begin += 64) {
        const size_t end = std::min(todo.size(), begin + 64);
        const std::vector<db::GraspRecord> chunk(todo.begin() + static_cast<std::ptrdiff_t>(begin),
                                                 todo.begin() + static_cast<std::ptrdiff_t>(end));
        const std::vector<PhysicsVerdict> verdicts = CheckGrasps(physics, chunk, a.threads);
        std::vector<db::PhysicsRecord> rows;
        for (size_t i = 0; i < chunk.size(); ++i) {
          const PhysicsVerdict& v = verdicts[i];
          rows.push_back(ToPhysicsRecord(v, chunk[i].id, protocol.name, pj));
          if (a.verbose) {
            std::string q;
            for (int h = 0; h < 2; ++h)
              for (size_t j = 0; j < v.closed_q[h].size(); ++j)
                q += StrPrintf(" %s %.3f/%.3f", v.hand_joint_names[h][j].c_str(), v.closed_q[h][j], v.stored_q[h][j]);
            std::printf("grasp %lld: %s slip %.1f mm %.1f deg %s; contacts %d+%d; pen %.1f mm; %.2f s;%s %s\n",
                        static_cast<long long>(chunk[i].id), v.holds ? "holds" : "drops", 1e3 * v.slip_m,
                        v.slip_rad * 180 / M_PI, v.worst_direction.c_str(), v.contacts_closed[0], v.contacts_closed[1],
                        1e3 * v.start_penetration, v.wall_s, q.c_str(), v.reason.c_str());
          }
          ++checked;
          held += v.holds ? 1 : 0;
          strict += v.holds_strict ? 1 : 0;
          penetrating += v.reason.rfind("penetrating start", 0) == 0 ? 1 : 0;
          total_sim += v.sim_s;
          total_check += v.wall_s;
        }
        gdb.UpsertPhysics(rows);
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    total_wall += wall;
    total_checked += checked;
    total_held += held;
    if (checked == 0) continue;
    std::printf("%s: object '%s': %lld of %lld grasps hold (%.1f %%; strict %lld; penetrating starts %lld) under "
                "'%s', %.1f grasps/s\n",
                a.db.c_str(), obj.name.c_str(), static_cast<long long>(held), static_cast<long long>(checked),
                100.0 * static_cast<double>(held) / static_cast<double>(checked), static_cast<long long>(strict),
                static_cast<long long>(penetrating), protocol.name.c_str(),
                wall > 0 ? static_cast<double>(checked) / wall : 0.0);
  }
  if (!a.object.empty() && !any_object) Fail("validate: '", a.db, "' has no object named '", a.object, "'");
  std::printf("%s: %lld of %lld grasps hold under '%s' (%lld already validated, skipped); %.0f simulated s in %.1f s "
              "(%.1f grasps/s; the simulations alone %.1f grasps per thread-second)\n",
              a.db.c_str(), static_cast<long long>(total_held), static_cast<long long>(total_checked),
              protocol.name.c_str(), static_cast<long long>(total_skipped), total_sim, total_wall,
              total_wall > 0 ? static_cast<double>(total_checked) / total_wall : 0.0,
              total_check > 0 ? static_cast<double>(total_checked) / total_check : 0.0);
  return 0;
}
#else
int RunValidate(const ValidateArgs&) {
  Fail("validate: this bigrasp was built without MuJoCo (BIGRASP_MUJOCO=OFF): install libmujoco-dev and "
       "libbullet-extras-dev (scripts/setup.sh installs them) and rebuild");
}
#endif

}  // namespace

void RegisterValidateCommand(CLI::App& app) {
  auto a = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Physics check of every stored grasp in MuJoCo (close both hands, push the object along 6 "
                  "directions); verdicts go to the database's physics table");
  cmd->add_option("DB", a->db, "Grasp database file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--robot", a->robot, "Robot profile the grasps were planned with")->required()->check(CLI::ExistingFile);
  cmd->add_option("--object", a->object, "Only this object (default: all)");
  cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--protocol", a->protocol, "dexgraspbench (default) or hands-off-5cm (the negative control)");
  cmd->add_option("--limit", a->limit, "At most this many grasps per object (the first by run and attempt)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--density", a->density, "Object density, kg/m^3 (default 200)");
  cmd->add_option("--mass", a->mass, "Every object this mass, kg, whatever its volume (DexGraspBench: 0.1)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--verbose", a->verbose, "One line per grasp: verdict, contacts, simulated vs stored hand joints");
  cmd->add_flag("--force", a->force, "Re-check grasps that already have a verdict under the protocol");
  cmd->add_option("--write-mjcf", a->write_mjcf, "Also write the MuJoCo model (MJCF) of the last object here");
  cmd->add_option("--filmstrip", a->filmstrip,
                  "Only simulate grasp --grasp and write its filmstrip PNG here (open, closed, the worst push); "
                  "no verdict is stored");
  cmd->add_option("--grasp", a->grasp, "The grasp id of --filmstrip");
  cmd->callback([a] { SetAction([a] { return RunValidate(*a); }); });
}

}  // namespace bigrasp::tools
