#include "tools/grasp_gltf.h"

#include <algorithm>
#include <optional>

#include "core/error.h"
#include "geometry/primitives.h"
#include "grasp/hand_model.h"
#include "tools/render_grasps.h"

namespace bigrasp::tools {

GltfLinks GltfLinksFromName(const std::string& name) {
  if (name == "hands") return GltfLinks::kHands;
  if (name == "arms") return GltfLinks::kArms;
  if (name == "robot") return GltfLinks::kRobot;
  Fail("render: --links '", name, "': expected hands, arms or robot");
}

GraspGltf BuildGraspGltf(const db::GraspDb& gdb, const std::string& object_name, const RobotProfile& profile,
                         const GraspGltfOptions& options) {
  ObjectWithGrasps og = LoadObjectWithGrasps(gdb, object_name);
  const db::ObjectRecord* obj = &og.object;
  const TriangleMesh& mesh = og.mesh_O;
  std::vector<db::GraspRecord>& grasps = og.grasps;
  std::stable_sort(grasps.begin(), grasps.end(),
                   [](const db::GraspRecord& a, const db::GraspRecord& b) { return a.epsilon > b.epsilon; });
  if (options.max_grasps > 0 && static_cast<int>(grasps.size()) > options.max_grasps) grasps.resize(options.max_grasps);

  const RobotModel& model = profile.model();
  // The links shown: the hands; or every link on a path from the Center of Arms to a hand (arms);
  // or all of them.
  std::vector<char> shown(model.num_links(), options.links == GltfLinks::kRobot ? 1 : 0);
  std::vector<int> side_of(model.num_links(), -1);
  const int coa = model.LinkIndex(profile.center_of_arms_link());
  for (Side s : {Side::kLeft, Side::kRight}) {
    for (int hl : profile.hand(s).link_indices) {
      side_of[hl] = static_cast<int>(s);
      shown[hl] = 1;
      if (options.links == GltfLinks::kArms)
        for (int k : model.LinkPath(coa, hl)) shown[k] = 1;
    }
  }
  GraspGltf out;
  interop::GltfScene& scene = out.scene;
  const int object_mesh = scene.AddMesh("object " + obj->name, mesh, Vec3(0.80, 0.78, 0.74));
  scene.AddNode("object " + obj->name, 0, Pose::Identity(), object_mesh);
  // One mesh per shown link (shared by every grasp's node of that link), coloured by hand.
  std::vector<int> link_mesh(model.num_links(), -1);
  const Vec3 colour[3] = {Vec3(0.55, 0.57, 0.62), Vec3(0.20, 0.45, 0.85), Vec3(0.85, 0.30, 0.25)};
  for (int k = 0; k < model.num_links(); ++k) {
    if (!shown[k]) continue;
    const TriangleMesh m = LinkCollisionMesh(model.link(k));
    if (m.triangles.empty()) continue;
    link_mesh[k] = scene.AddMesh(model.link(k).name, m, colour[side_of[k] + 1]);
  }
  const int contact_mesh = scene.AddMesh("contact", MakeSphere(0.005, 2), Vec3(0.95, 0.85, 0.10));
  for (const db::GraspRecord& g : grasps) {
    JointOverrides overrides;
    const VecX q = profile.ConfigurationFromJoints(
        g.joints, "render: database '" + gdb.path() + "', grasp " + std::to_string(g.id), &overrides);
    const std::vector<Pose> X_BK = model.ForwardKinematics(q, overrides);
    const Pose X_OB = profile.BaseInObject(g.X_OL.ToPose(), X_BK);
    const int group = scene.AddNode("grasp " + std::to_string(g.id), 0, Pose::Identity(), -1,
                                    StrCat("{\"grasp_id\": ", g.id, ", \"epsilon\": ", g.epsilon, "}"));
    for (int k = 0; k < model.num_links(); ++k) {
      if (link_mesh[k] >= 0) scene.AddNode(model.link(k).name, group, X_OB * X_BK[k], link_mesh[k]);
    }
    for (size_t c = 0; c < g.contacts.size(); ++c) {
      const db::ContactRecord& ct = g.contacts[c];
      Pose X = Pose::Identity();
      X.translation() = ct.p_OQ_O;
      scene.AddNode(StrCat("contact ", c, " ", ct.hand, " ", ct.link), group, X, contact_mesh);
      const int normal = scene.AddMesh(StrCat("normal ", g.id, " ", c), MakeTube(ct.p_OQ_O, ct.p_OQ_O + 0.03 * ct.n_O, 0.001, 8),
                                       Vec3(0.1, 0.1, 0.1));
      scene.AddNode(StrCat("normal ", c), group, Pose::Identity(), normal);
    }
    out.grasp_ids.push_back(g.id);
    out.epsilon.push_back(g.epsilon);
  }
  return out;
}

}  // namespace bigrasp::tools
