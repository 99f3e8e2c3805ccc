// Per-link collision geometry of a RobotModel for robot setup: the shapes of every link's
// <collision> elements (loaded once through the collision layer) and their bounds in the link
// frame K. Metres.
#pragma once

#include <vector>

#include "collision/collision.h"
#include "core/types.h"
#include "kinematics/robot_model.h"

namespace bigrasp {

class LinkGeometry {
 public:
  struct Shape {
    CollisionGeometry geometry;
    Pose X_KS;  ///< Shape (geometry) frame in the link frame K.
  };

  /// Loads every link's collision shapes (meshes with the URDF scale). Throws Error if a mesh
  /// cannot be loaded.
  explicit LinkGeometry(const RobotModel& model);

  int num_links() const { return static_cast<int>(shapes_.size()); }
  bool has_geometry(int link) const { return !shapes_.at(link).empty(); }
  const std::vector<Shape>& shapes(int link) const { return shapes_.at(link); }
  /// Axis-aligned bounds of the link's shapes in K (empty box without geometry).
  const Eigen::AlignedBox3d& bounds_K(int link) const { return bounds_K_.at(link); }
  /// Centre of bounds_K (the link's representative point, e.g. a fingertip), in K.
  Vec3 center_K(int link) const { return bounds_K_.at(link).center(); }

  /// Distance [m] from point p_B (in the frame of X_BK) to the link's geometry posed at X_BK
  /// (unsigned; 0 if touching). +inf for a link without geometry.
  double DistanceToPoint(int link, const Pose& X_BK, const Vec3& p_B) const;
  /// Distance [m] between two links' geometry posed at X_BA and X_BB (0 if they touch or overlap);
  /// +inf if either has none.
  double DistanceBetween(int link_a, const Pose& X_BA, int link_b, const Pose& X_BB) const;
  /// The corners of each shape's local bounds, in K (8 per shape): a cloud for principal axes.
  std::vector<Vec3> BoundsCorners_K(int link) const;

 private:
  std::vector<std::vector<Shape>> shapes_;
  std::vector<Eigen::AlignedBox3d> bounds_K_;
};

}  // namespace bigrasp
