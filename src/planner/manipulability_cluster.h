// Manipulability clusters (paper Sec. IV-E): the extents of the Center of Arms motion that keeps
// both hands on their grasps. C is moved along each of its 6 local axes (x, y, z translations in
// m; roll, pitch, yaw rotations about C's own x, y, z in rad), both directions, in steps, until an
// arm can no longer keep its hand on its grasp within its joint limits (or `feasible` fails, e.g.
// a collision). The 12 extents define a 6D ellipsoid (semi-axes (e- + e+)/2 per axis); its volume
// pi^3/6 * prod(a_i) (units m^3 rad^3) is the cluster size. A zero extent on any axis gives zero
// volume: the planner discards such grasps (Algorithm 1, line 15), so the search tries the first
// step of all 12 directions before sweeping any further and stops when an axis is blocked both ways
// (same extents and volumes as sweeping one direction after the other).
#pragma once

#include <array>
#include <functional>

#include "planner/bimanual_kinematics.h"

namespace bigrasp {

struct ClusterOptions {
  double step_translation = 0.02;  ///< m
  double max_translation = 0.2;    ///< m, per direction
  double step_rotation = 0.1;      ///< rad
  double max_rotation = 1.0;       ///< rad, per direction
  int bisections = 2;              ///< refinement of the last step (halves it each time)
  ArmResolveOptions resolve;
};

struct ManipulabilityCluster {
  /// (x-, x+, y-, y+, z-, z+, roll-, roll+, pitch-, pitch+, yaw-, yaw+), all >= 0.
  std::array<double, 12> extents{};
  double volume = 0.0;
  int steps = 0;  ///< Moves evaluated (each: two local IK solves + feasibility).
};

/// Volume of the 6D ellipsoid with semi-axes (e[2k] + e[2k+1]) / 2.
double ClusterVolume(const std::array<double, 12>& extents);

/// One move of the search, as reported to a ClusterObserver: C moved along extent `extent` (index
/// into ManipulabilityCluster::extents) from offset t_from to t_to (>= 0, m or rad along the
/// extent's direction), both arms re-solved locally from q_from (the configuration at t_from).
/// q_to: the re-solved configuration if the move was accepted (IK solved and `feasible`), else
/// null. References are valid only during the call.
struct ClusterTrial {
  int extent = 0;
  double t_from = 0.0, t_to = 0.0;
  const VecX* q_from = nullptr;
  const VecX* q_to = nullptr;
};
/// Sees every move of the search in order (for tests and diagnostics; empty = none).
using ClusterObserver = std::function<void(const ClusterTrial&)>;

/// Computes the cluster of the configuration q_robot (both hands at X_OL, X_OR).
ManipulabilityCluster ComputeManipulabilityCluster(const BimanualChains& chains, const Pose& X_OL,
                                                   const Pose& X_OR, const VecX& q_robot,
                                                   const ClusterOptions& options,
                                                   const ConfigPredicate& feasible,
                                                   BimanualWorkspace& ws,
                                                   const ClusterObserver& observe = {});

}  // namespace bigrasp
