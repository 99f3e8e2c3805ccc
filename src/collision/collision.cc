#include "collision/collision.h"

#include <algorithm>
#include <cmath>

#include <fcl/fcl.h>

#include "core/error.h"

namespace bigrasp {

struct CollisionGeometry::Impl {
  CollisionGeometry::Kind kind;
  std::shared_ptr<fcl::CollisionGeometryd> fcl_geometry;
  Eigen::AlignedBox3d bounds;
  int triangles = 0;
};

namespace {

CollisionGeometry::Impl* NewImpl(CollisionGeometry::Kind kind, std::shared_ptr<fcl::CollisionGeometryd> g) {
  auto* impl = new CollisionGeometry::Impl;
  impl->kind = kind;
  g->computeLocalAABB();
  impl->bounds = Eigen::AlignedBox3d(g->aabb_local.min_, g->aabb_local.max_);
  impl->fcl_geometry = std::move(g);
  return impl;
}

void CheckPositive(const char* what, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) Fail("collision geometry ", what, " = ", v, "; expected a finite value > 0");
}

fcl::Transform3d ToFcl(const Pose& X) {
  fcl::Transform3d t;
  t.matrix() = X.matrix();
  return t;
}

// Per-thread FCL request objects (requests are read-only but reused to avoid construction cost).
fcl::CollisionRequestd& ThreadCollisionRequest() {
  thread_local fcl::CollisionRequestd request(1, false);
  return request;
}
fcl::DistanceRequestd& ThreadDistanceRequest() {
  // libccd GJK with a 1e-9 m tolerance (the default 1e-6 gave 3.5e-6 m errors for box/box).
  thread_local fcl::DistanceRequestd request(false, false, 0.0, 0.0, 1e-9, fcl::GST_LIBCCD);
  return request;
}

}  // namespace

CollisionGeometry CollisionGeometry::FromMesh(const TriangleMesh& mesh) {
  const std::string name = mesh.source.empty() ? std::string("<mesh>") : mesh.source;
  if (mesh.triangles.empty()) Fail("collision mesh '", name, "': 0 triangles; expected a triangle mesh");
  std::vector<fcl::Vector3d> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  const int nv = static_cast<int>(mesh.vertices.size());
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    if (t.minCoeff() < 0 || t.maxCoeff() >= nv)
      Fail("collision mesh '", name, "': triangle ", i, " has vertex index out of range [0, ", nv, ")");
    tris.emplace_back(t[0], t[1], t[2]);
  }
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(tris.size()), nv);
  model->addSubModel(points, tris);
  model->endModel();
  auto* impl = NewImpl(Kind::kMesh, model);
  impl->triangles = static_cast<int>(tris.size());
  return CollisionGeometry(std::shared_ptr<const Impl>(impl));
}

CollisionGeometry CollisionGeometry::Box(const Vec3& size) {
  CheckPositive("box size x", size.x());
  CheckPositive("box size y", size.y());
  CheckPositive("box size z", size.z());
  return CollisionGeometry(std::shared_ptr<const Impl>(NewImpl(Kind::kBox, std::make_shared<fcl::Boxd>(size))));
}

CollisionGeometry CollisionGeometry::Cylinder(double r, double len) {
  CheckPositive("cylinder radius", r);
  CheckPositive("cylinder length", len);
  return CollisionGeometry(
      std::shared_ptr<const Impl>(NewImpl(Kind::kCylinder, std::make_shared<fcl::Cylinderd>(r, len))));
}

CollisionGeometry CollisionGeometry::Sphere(double r) {
  CheckPositive("sphere radius", r);
  return CollisionGeometry(std::shared_ptr<const Impl>(NewImpl(Kind::kSphere, std::make_shared<fcl::Sphered>(r))));
}

CollisionGeometry CollisionGeometry::Capsule(double r, double len) {
  CheckPositive("capsule radius", r);
  if (!(len >= 0.0) || !std::isfinite(len)) Fail("collision geometry capsule length = ", len, "; expected >= 0");
  return CollisionGeometry(
      std::shared_ptr<const Impl>(NewImpl(Kind::kCapsule, std::make_shared<fcl::Capsuled>(r, len))));
}

CollisionGeometry::Kind CollisionGeometry::kind() const { return impl_->kind; }
Eigen::AlignedBox3d CollisionGeometry::local_bounds() const { return impl_->bounds; }
int CollisionGeometry::num_triangles() const { return impl_->triangles; }

namespace {
bool CollideFcl(const fcl::CollisionGeometryd* a, const fcl::Transform3d& X_WA, const fcl::CollisionGeometryd* b,
                const fcl::Transform3d& X_WB) {
  fcl::CollisionResultd result;
  return fcl::collide(a, X_WA, b, X_WB, ThreadCollisionRequest(), result) > 0;
}
}  // namespace

bool Collide(const CollisionGeometry& a, const Pose& X_WA, const CollisionGeometry& b, const Pose& X_WB) {
  return CollideFcl(a.impl().fcl_geometry.get(), ToFcl(X_WA), b.impl().fcl_geometry.get(), ToFcl(X_WB));
}

double Distance(const CollisionGeometry& a, const Pose& X_WA, const CollisionGeometry& b, const Pose& X_WB) {
  fcl::DistanceResultd result;
  const double d = fcl::distance(a.impl().fcl_geometry.get(), ToFcl(X_WA), b.impl().fcl_geometry.get(), ToFcl(X_WB),
                                 ThreadDistanceRequest(), result);
  return std::max(0.0, d);
}

// ---- CollisionWorld ---------------------------------------------------------------------------

int CollisionWorld::AddShape(const CollisionGeometry& geometry, int body, int group, const Pose& X_BG) {
  if (body < 0) Fail("collision world: body index ", body, "; expected >= 0");
  for (const Shape& s : shapes_)
    if (s.body == body && s.group != group)
      Fail("collision world: body ", body, " already has group ", s.group, "; got group ", group);
  shapes_.push_back(Shape{geometry, body, group, X_BG});
  num_bodies_ = std::max(num_bodies_, body + 1);
  return static_cast<int>(shapes_.size()) - 1;
}

void CollisionWorld::IgnorePair(int body_a, int body_b) {
  const std::pair<int, int> p(std::min(body_a, body_b), std::max(body_a, body_b));
  auto it = std::lower_bound(ignored_.begin(), ignored_.end(), p);
  if (it == ignored_.end() || *it != p) ignored_.insert(it, p);
}

bool CollisionWorld::IsIgnored(int body_a, int body_b) const {
  const std::pair<int, int> p(std::min(body_a, body_b), std::max(body_a, body_b));
  return std::binary_search(ignored_.begin(), ignored_.end(), p);
}

struct CollisionWorldState::Impl {
  const CollisionWorld* world;
  std::vector<fcl::Transform3d> X_WG;  // per shape
  std::vector<Eigen::AlignedBox3d> bounds_W;  // per shape
  std::vector<Pose> X_WB;  // per body

  void UpdateShape(int i) {
    const CollisionWorld::Shape& s = world->shapes()[i];
    const Pose X_WG_pose = X_WB[s.body] * s.X_BG;
    X_WG[i] = ToFcl(X_WG_pose);
    // World AABB of the rotated local box (exact for the box, conservative for the shape).
    const Eigen::AlignedBox3d& local = s.geometry.local_bounds();
    const Vec3 center = X_WG_pose * local.center();
    const Vec3 half = X_WG_pose.linear().cwiseAbs() * (0.5 * local.sizes());
    bounds_W[i] = Eigen::AlignedBox3d(center - half, center + half);
  }

  bool Selected(int i, int j, const CollisionFilter& f) const {
    const auto& si = world->shapes()[i];
    const auto& sj = world->shapes()[j];
    if (si.body == sj.body) return false;
    const bool groups = (si.group == f.group_a && sj.group == f.group_b) ||
                        (si.group == f.group_b && sj.group == f.group_a);
    return groups && !world->IsIgnored(si.body, sj.body);
  }

  template <typename OnHit>
  void ForEachCollision(const CollisionFilter& f, OnHit on_hit) const {
    const int n = world->num_shapes();
    const auto& shapes = world->shapes();
    for (int i = 0; i < n; ++i) {
      if (shapes[i].group != f.group_a && shapes[i].group != f.group_b) continue;
      for (int j = i + 1; j < n; ++j) {
        if (!Selected(i, j, f) || !bounds_W[i].intersects(bounds_W[j])) continue;
        if (CollideFcl(shapes[i].geometry.impl().fcl_geometry.get(), X_WG[i],
                       shapes[j].geometry.impl().fcl_geometry.get(), X_WG[j])) {
          if (!on_hit(CollisionPair{shapes[i].body, shapes[j].body, i, j})) return;
        }
      }
    }
  }
};

CollisionWorldState::CollisionWorldState(const CollisionWorld& world) : impl_(std::make_unique<Impl>()) {
  impl_->world = &world;
  impl_->X_WG.resize(world.num_shapes(), fcl::Transform3d::Identity());
  impl_->bounds_W.resize(world.num_shapes());
  impl_->X_WB.assign(world.num_bodies(), Pose::Identity());
  for (int i = 0; i < world.num_shapes(); ++i) impl_->UpdateShape(i);
}
CollisionWorldState::~CollisionWorldState() = default;
CollisionWorldState::CollisionWorldState(CollisionWorldState&&) noexcept = default;
CollisionWorldState& CollisionWorldState::operator=(CollisionWorldState&&) noexcept = default;

void CollisionWorldState::SetPoses(const std::vector<Pose>& X_WB) {
  if (static_cast<int>(X_WB.size()) < impl_->world->num_bodies())
    Fail("collision world: ", X_WB.size(), " body poses; expected ", impl_->world->num_bodies());
  std::copy(X_WB.begin(), X_WB.begin() + impl_->world->num_bodies(), impl_->X_WB.begin());
  for (int i = 0; i < impl_->world->num_shapes(); ++i) impl_->UpdateShape(i);
}

void CollisionWorldState::SetBodyPose(int body, const Pose& X_WB) {
  if (body < 0 || body >= impl_->world->num_bodies())
    Fail("collision world: body index ", body, " out of range [0, ", impl_->world->num_bodies(), ")");
  impl_->X_WB[body] = X_WB;
  for (int i = 0; i < impl_->world->num_shapes(); ++i)
    if (impl_->world->shapes()[i].body == body) impl_->UpdateShape(i);
}

bool CollisionWorldState::AnyCollision(const CollisionFilter& filter, CollisionPair* first) const {
  bool hit = false;
  impl_->ForEachCollision(filter, [&](const CollisionPair& p) {
    hit = true;
    if (first) *first = p;
    return false;
  });
  return hit;
}

std::vector<CollisionPair> CollisionWorldState::AllCollisions(const CollisionFilter& filter) const {
  std::vector<CollisionPair> out;
  impl_->ForEachCollision(filter, [&](const CollisionPair& p) {
    out.push_back(p);
    return true;
  });
  return out;
}

}  // namespace bigrasp
