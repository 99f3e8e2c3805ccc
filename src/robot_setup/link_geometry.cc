#include "robot_setup/link_geometry.h"

#include <limits>

#include "collision/robot_collision.h"

namespace bigrasp {

namespace {
// The "point" of DistanceToPoint: a sphere this small, its radius added back (m).
constexpr double kPointRadius = 1e-5;
}  // namespace

LinkGeometry::LinkGeometry(const RobotModel& model)
    : shapes_(model.num_links()), bounds_K_(model.num_links()) {
  // RobotCollisionModel loads every mesh file once; its world lists the shapes per link (body).
  const RobotCollisionModel collision(model, {});
  for (const CollisionWorld::Shape& s : collision.world().shapes()) {
    shapes_[s.body].push_back({s.geometry, s.X_BG});
    const Eigen::AlignedBox3d local = s.geometry.local_bounds();
    for (int corner = 0; corner < 8; ++corner) {
      bounds_K_[s.body].extend(s.X_BG * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
    }
  }
}

double LinkGeometry::DistanceToPoint(int link, const Pose& X_BK, const Vec3& p_B) const {
  static const CollisionGeometry point = CollisionGeometry::Sphere(kPointRadius);
  Pose X_BP = Pose::Identity();
  X_BP.translation() = p_B;
  double best = std::numeric_limits<double>::infinity();
  for (const Shape& s : shapes_.at(link)) {
    best = std::min(best, Distance(s.geometry, X_BK * s.X_KS, point, X_BP) + kPointRadius);
  }
  return best;
}

double LinkGeometry::DistanceBetween(int link_a, const Pose& X_BA, int link_b, const Pose& X_BB) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Shape& a : shapes_.at(link_a)) {
    for (const Shape& b : shapes_.at(link_b)) {
      best = std::min(best, Distance(a.geometry, X_BA * a.X_KS, b.geometry, X_BB * b.X_KS));
    }
  }
  return best;
}

std::vector<Vec3> LinkGeometry::BoundsCorners_K(int link) const {
  std::vector<Vec3> out;
  for (const Shape& s : shapes_.at(link)) {
    const Eigen::AlignedBox3d local = s.geometry.local_bounds();
    for (int c = 0; c < 8; ++c) out.push_back(s.X_KS * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  }
  return out;
}

}  // namespace bigrasp
