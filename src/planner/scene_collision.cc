#include "planner/scene_collision.h"

#include <fcl/narrowphase/collision.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>

#include <memory>
#include <vector>

#include "core/error.h"
#include "geometry/mesh_io.h"

namespace bigrasp {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> MeshGeometry(const TriangleMesh& m) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> v(m.vertices.begin(), m.vertices.end());
  std::vector<fcl::Triangle> t;
  t.reserve(m.triangles.size());
  for (const auto& tri : m.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
  model->beginModel(static_cast<int>(t.size()), static_cast<int>(v.size()));
  model->addSubModel(v, t);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

struct ShapeGeom {
  int link = -1;
  Geometry geom;
  Pose X_KS;
  Vec3 center_K;  // bounding sphere
  double radius = 0;
};

}  // namespace

struct SceneCollision::Impl {
  const RobotModel* model = nullptr;
  std::vector<ShapeGeom> shapes;
  std::vector<std::pair<int, int>> self_pairs;  // shape index pairs to check
  std::vector<char> is_hand_link;
  Geometry object;
  Vec3 object_center;
  double object_radius = 0;
};

struct SceneCollisionWorkspace::Impl {
  std::vector<Pose> X_BK;
  std::vector<Pose> X_OS;  // per shape
  VecX q;
};

SceneCollision::SceneCollision(const RobotProfile& profile, const TriangleMesh& object_O)
    : impl_(std::make_unique<Impl>()) {
  const RobotModel& model = profile.model();
  impl_->model = &model;
  impl_->is_hand_link.assign(model.num_links(), 0);
  for (Side s : {Side::kLeft, Side::kRight})
    for (int k : profile.hand(s).link_indices) impl_->is_hand_link[k] = 1;
  for (int k = 0; k < model.num_links(); ++k) {
    for (const Shape& s : model.link(k).collision) {
      ShapeGeom g;
      g.link = k;
      g.X_KS = s.X_KS;
      switch (s.type) {
        case Shape::Type::kBox:
          g.geom = std::make_shared<fcl::Boxd>(s.box_size.x(), s.box_size.y(), s.box_size.z());
          g.center_K = s.X_KS.translation();
          g.radius = 0.5 * s.box_size.norm();
          break;
        case Shape::Type::kCylinder:
          g.geom = std::make_shared<fcl::Cylinderd>(s.radius, s.length);
          g.center_K = s.X_KS.translation();
          g.radius = std::hypot(s.radius, 0.5 * s.length);
          break;
        case Shape::Type::kSphere:
          g.geom = std::make_shared<fcl::Sphered>(s.radius);
          g.center_K = s.X_KS.translation();
          g.radius = s.radius;
          break;
        case Shape::Type::kMesh: {
          TriangleMesh m = LoadMesh(s.mesh_path);
          for (auto& v : m.vertices) v = v.cwiseProduct(s.mesh_scale);
          g.geom = MeshGeometry(m);
          const Eigen::AlignedBox3d b = m.Bounds();
          g.center_K = s.X_KS * b.center();
          g.radius = 0.5 * b.diagonal().norm();
          break;
        }
      }
      impl_->shapes.push_back(std::move(g));
    }
  }
  for (size_t i = 0; i < impl_->shapes.size(); ++i)
    for (size_t j = i + 1; j < impl_->shapes.size(); ++j) {
      const int a = impl_->shapes[i].link, b = impl_->shapes[j].link;
      if (a == b || profile.IsIgnoredPair(a, b)) continue;
      impl_->self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  impl_->object = MeshGeometry(object_O);
  const Eigen::AlignedBox3d ob = object_O.Bounds();
  impl_->object_center = ob.center();
  impl_->object_radius = 0.5 * ob.diagonal().norm();
}

SceneCollision::~SceneCollision() = default;
SceneCollision::SceneCollision(SceneCollision&&) noexcept = default;

SceneCollisionWorkspace::SceneCollisionWorkspace(const SceneCollision& scene)
    : impl_(std::make_unique<Impl>()) {
  impl_->X_BK.resize(scene.impl().model->num_links());
  impl_->X_OS.resize(scene.impl().shapes.size());
}
SceneCollisionWorkspace::~SceneCollisionWorkspace() = default;

bool SceneCollision::InCollision(const VecX& q_robot, const Pose& X_OB, Mode mode,
                                 SceneCollisionWorkspace& wsp) const {
  const Impl& s = *impl_;
  SceneCollisionWorkspace::Impl& ws = wsp.impl();
  s.model->ForwardKinematics(q_robot, &ws.X_BK);
  fcl::CollisionRequestd request;  // first contact only
  fcl::CollisionResultd result;
  for (size_t i = 0; i < s.shapes.size(); ++i) ws.X_OS[i] = X_OB * ws.X_BK[s.shapes[i].link] * s.shapes[i].X_KS;
  // Robot vs object.
  const fcl::Transform3d I = fcl::Transform3d::Identity();
  for (size_t i = 0; i < s.shapes.size(); ++i) {
    const ShapeGeom& g = s.shapes[i];
    if (mode == kBodyOnly && s.is_hand_link[g.link]) continue;
    const Vec3 c = X_OB * ws.X_BK[g.link] * g.center_K;
    if ((c - s.object_center).norm() > g.radius + s.object_radius) continue;
    result.clear();
    if (fcl::collide(g.geom.get(), fcl::Transform3d(ws.X_OS[i].matrix()), s.object.get(), I, request, result) > 0)
      return true;
  }
  // Self-collision.
  for (const auto& [i, j] : s.self_pairs) {
    const ShapeGeom& a = s.shapes[i];
    const ShapeGeom& b = s.shapes[j];
    const Vec3 ca = ws.X_BK[a.link] * a.center_K, cb = ws.X_BK[b.link] * b.center_K;
    if ((ca - cb).norm() > a.radius + b.radius) continue;
    result.clear();
    if (fcl::collide(a.geom.get(), fcl::Transform3d(ws.X_OS[i].matrix()), b.geom.get(),
                     fcl::Transform3d(ws.X_OS[j].matrix()), request, result) > 0)
      return true;
  }
  return false;
}

}  // namespace bigrasp
