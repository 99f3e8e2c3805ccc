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

}  // namespace bigrasp
