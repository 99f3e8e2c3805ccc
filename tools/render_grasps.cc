#include "tools/render_grasps.h"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/pose.h"
#include "geometry/mesh_repair.h"
#include "query/recheck.h"
#include "grasp/hand_model.h"
#include "render/camera.h"
#include "render/colormap.h"
#include "render/draw2d.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"

namespace bigrasp::tools {

ObjectWithGrasps LoadObjectWithGrasps(const db::GraspDb& gdb, const std::string& object_name) {
  std::optional<db::ObjectRecord> obj;
  std::vector<db::GraspRecord> grasps;
  gdb.ReadSnapshot([&] {  // one snapshot while a plan appends
    obj = gdb.FindObject(object_name);
    if (obj) grasps = gdb.ReadGrasps(obj->id);
  });
  if (!obj) Fail("render: database '", gdb.path(), "' has no object named '", object_name, "'");
  if (grasps.empty()) Fail("render: object '", object_name, "' has no grasps in '", gdb.path(), "'");
  MeshLoadOptions lo;
  lo.scale = obj->scale;
  // The mesh as the first grasp's run loaded it (its mesh repair).
  const std::optional<db::RunRecord> run = gdb.ReadRun(grasps.front().run_id);
  TriangleMesh mesh = LoadRepairedMesh(obj->mesh_path, lo, MeshRepairFromRunParams(run ? run->params_json : "{}"));
  return ObjectWithGrasps{*obj, std::move(grasps), std::move(mesh)};
}

void RenderGraspsPng(const db::GraspDb& gdb, const std::string& object_name,
                     const RobotProfile& profile, const std::string& png_path, int num_posed) {
  ObjectWithGrasps og = LoadObjectWithGrasps(gdb, object_name);
  const TriangleMesh& mesh = og.mesh_O;
  std::vector<db::GraspRecord>& grasps = og.grasps;
  const RobotModel& model = profile.model();
  std::vector<TriangleMesh> link_mesh(model.num_links());
  for (int k = 0; k < model.num_links(); ++k) link_mesh[k] = LinkCollisionMesh(model.link(k));
  const int coa = model.LinkIndex(profile.center_of_arms_link());

  // Links drawn: the arm and hand links (every link on a path from the Center of Arms to a hand
  // link), not the torso and platform, so the object stays visible.
  std::vector<char> drawn(model.num_links(), 0);
  for (Side s : {Side::kLeft, Side::kRight})
    for (int hl : profile.hand(s).link_indices)
      for (int k : model.LinkPath(coa, hl)) drawn[k] = 1;
  for (Side s : {Side::kLeft, Side::kRight})
    for (int k : model.LinkPath(coa, profile.hand(s).grasp_link_index)) drawn[k] = 1;
  drawn[coa] = 0;

  std::sort(grasps.begin(), grasps.end(),
            [](const db::GraspRecord& a, const db::GraspRecord& b) { return a.epsilon > b.epsilon; });
  const Vec3 object_rgb(0.80, 0.78, 0.74);
  const Vec3 view = Vec3(0.6, 1.0, -0.55).normalized();  // from front-left, above
  const int width = 900, height = 760;

  // One panel per grasp: arms and hands posed, contacts and normals, seen from behind-above the
  // Center of Arms so that both hands are visible.
  std::vector<render::Image> panels;
  const int n = std::min<int>(num_posed, static_cast<int>(grasps.size()));
  for (int i = 0; i < n; ++i) {
    const db::GraspRecord& g = grasps[i];
    render::Scene posed;
    posed.AddMesh(mesh, Pose::Identity(), object_rgb);
    // The stored joints, mimic finger joints included (adaptive closing decouples them), on the
    // open-hands reference configuration (RobotProfile::ConfigurationFromJoints, the query's rule).
    JointOverrides overrides;
    const VecX q = profile.ConfigurationFromJoints(
        g.joints, "render: database '" + gdb.path() + "', grasp " + std::to_string(g.id), &overrides);
    const auto X_BK = model.ForwardKinematics(q, overrides);
    const Pose X_OB = profile.BaseInObject(g.X_OL.ToPose(), X_BK);
    const Vec3 rgb = render::CategoryColor(i);
    for (int k = 0; k < model.num_links(); ++k)
      if (drawn[k] && !link_mesh[k].triangles.empty()) posed.AddMesh(link_mesh[k], X_OB * X_BK[k], rgb);
    for (const auto& c : g.contacts) {
      posed.AddSphere(c.p_OQ_O, 0.005, Vec3(0.9, 0.1, 0.1));
      posed.AddCylinder(c.p_OQ_O, c.p_OQ_O + 0.03 * c.n_O, 0.0012, Vec3(0.1, 0.1, 0.1));
    }
    // View: from behind the robot's shoulders (the Center of Arms' -y, its forward axis is +y),
    // raised, looking at the object.
    const Pose X_OC = g.X_OC.ToPose();
    const Vec3 fwd = X_OC.linear().col(1), up = X_OC.linear().col(2);
    const Vec3 view_dir = (fwd - 0.8 * up + 0.35 * X_OC.linear().col(0)).normalized();
    const render::Camera cam = render::Camera::Fit(posed.Bounds(), view_dir, up, width / 2 + 100, height / 2 + 60);
    render::Image img = render::RenderScene(posed, cam);
    char title[160];
    std::snprintf(title, sizeof(title), "grasp %lld: eps %.3f, m %.3f/%.3f", static_cast<long long>(g.id),
                  g.epsilon, g.manip_left, g.manip_right);
    render::DrawText(&img, 8, 8, title, Vec3(0, 0, 0), 2);
    panels.push_back(std::move(img));
    // Each hand close up: its links, the object around them, its contacts and normals, seen along
    // the grasp frame's wrap axis (y; the fingers curl in the picture) from slightly behind the palm.
    for (Side s : {Side::kLeft, Side::kRight}) {
      const char hand_char = s == Side::kLeft ? 'L' : 'R';
      const Pose X_OG = X_OB * profile.X_BG(s, X_BK);
      render::Scene near;
      near.AddMesh(mesh, Pose::Identity(), object_rgb, 0.5);
      Eigen::AlignedBox3d box;
      for (int k : profile.hand(s).link_indices) {
        if (link_mesh[k].triangles.empty()) continue;
        near.AddMesh(link_mesh[k], X_OB * X_BK[k], rgb);
        for (const Vec3& v : link_mesh[k].vertices) box.extend(X_OB * X_BK[k] * v);
      }
      int n_contacts = 0;
      for (const auto& c : g.contacts) {
        if (c.hand != hand_char) continue;
        near.AddSphere(c.p_OQ_O, 0.0035, Vec3(0.9, 0.1, 0.1));
        near.AddArrow(c.p_OQ_O, c.n_O, 0.02, 0.0008, Vec3(0.1, 0.6, 0.15));
        box.extend(c.p_OQ_O);
        ++n_contacts;
      }
      if (box.isEmpty()) box.extend(X_OG.translation());
      box.min().array() -= 0.01;
      box.max().array() += 0.01;
      const Vec3 close_dir = (X_OG.linear().col(1) + 0.2 * X_OG.linear().col(0)).normalized();
      const render::Camera close = render::Camera::Fit(box, close_dir, -X_OG.linear().col(2), 360, height / 2 + 60);
      render::Image ci = render::RenderScene(near, close);
      char sub[96];
      std::snprintf(sub, sizeof(sub), "%s hand: %d contacts", SideName(s), n_contacts);
      render::DrawText(&ci, 8, 8, sub, Vec3(0, 0, 0), 2);
      panels.push_back(std::move(ci));
    }
  }
  render::Image left = render::Tile(panels, 3, 4);
  render::DrawText(&left, 8, left.height - 24, object_name + ": best " + std::to_string(n) + " grasps by epsilon", Vec3(0, 0, 0), 2);

  // Right panel: clusters of all grasps as ellipsoids at the Center of Arms.
  render::Scene clusters;
  clusters.AddMesh(mesh, Pose::Identity(), object_rgb);
  double vmax = 0;
  for (const auto& g : grasps) vmax = std::max(vmax, g.cluster_volume);
  for (const auto& g : grasps) {
    const auto& e = g.cluster_extents;  // offsets: lo <= 0 <= hi
    const Vec3 radii(0.5 * (e[1] - e[0]), 0.5 * (e[3] - e[2]), 0.5 * (e[5] - e[4]));
    Pose X_OE = g.X_OC.ToPose();
    X_OE.translation() += X_OE.linear() * Vec3(0.5 * (e[1] + e[0]), 0.5 * (e[3] + e[2]), 0.5 * (e[5] + e[4]));
    const double t = vmax > 0 ? std::cbrt(g.cluster_volume / vmax) : 0.5;
    clusters.AddEllipsoid(X_OE, radii.cwiseMax(Vec3::Constant(0.002)), render::ColorMapJet(t), 0.55);
    clusters.AddSphere(g.X_OC.ToPose().translation(), 0.006, Vec3(0.1, 0.1, 0.1));
  }
  render::Camera cam_cl = render::Camera::Fit(clusters.Bounds(), view, Vec3(0, 0, 1), width, left.height);
  render::Image right = render::RenderScene(clusters, cam_cl);
  render::DrawText(&right, 12, 12, std::to_string(grasps.size()) + " manipulability clusters (Center of Arms)", Vec3(0, 0, 0), 2);
  render::DrawColorBar(&right, width - 150, 60, 20, 240, render::ColorMapJet, 0.0, vmax, "volume");
  render::WritePng(render::Tile({left, right}, 2, 8), png_path);
}

}  // namespace bigrasp::tools
