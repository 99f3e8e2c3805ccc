#include "planner/manipulability_cluster.h"

#include <array>
#include <cmath>

#include "core/pose.h"

namespace bigrasp {

double ClusterVolume(const std::array<double, 12>& e) {
  double v = M_PI * M_PI * M_PI / 6.0;  // volume of the unit 6-ball
  for (int k = 0; k < 6; ++k) v *= 0.5 * (e[2 * k] + e[2 * k + 1]);
  return v;
}

ManipulabilityCluster ComputeManipulabilityCluster(const BimanualChains& chains, const Pose& X_OL,
                                                   const Pose& X_OR, const VecX& q_robot,
                                                   const ClusterOptions& opt,
                                                   const ConfigPredicate& feasible,
                                                   BimanualWorkspace& ws,
                                                   const ClusterObserver& observe) {
  ManipulabilityCluster cluster;
  const Pose X_OC = CenterOfArmsInObject(chains, X_OL, q_robot, ws);
  // Per extent (direction) its own path: every move continues from the direction's last good
  // configuration, starting at q_robot; the directions do not depend on each other.
  struct Direction {
    double t_good = 0.0;
    VecX q_good;
    bool open = true;  // not blocked yet
  };
  std::array<Direction, 12> dirs;
  VecX q_try(q_robot.size());
  auto step_of = [&](int extent) { return extent >= 6 ? opt.step_rotation : opt.step_translation; };
  auto steps_of = [&](int extent) {  // moves of a direction that is never blocked
    const double max = extent >= 6 ? opt.max_rotation : opt.max_translation;
    return static_cast<int>(std::floor(max / step_of(extent) + 1e-9));
  };
  auto try_at = [&](int extent, double t) {
    Direction& d = dirs[extent];
    Vec6 twist = Vec6::Zero();
    twist[extent / 2] = (extent % 2 ? 1.0 : -1.0) * t;
    q_try = d.q_good;  // continue from the last good configuration (a continuous path)
    ++cluster.steps;
    const bool ok = ResolveArmsForCenterOfArms(chains, X_OL, X_OR, MoveLocal(X_OC, twist), opt.resolve, ws,
                                               &q_try) &&
                    (!feasible || feasible(q_try));
    if (observe) observe(ClusterTrial{extent, d.t_good, t, &d.q_good, ok ? &q_try : nullptr});
    return ok;
  };
  // One move of a direction to t: accepted, or the direction is blocked and its last step bisected.
  auto advance = [&](int extent, double t) {
    Direction& d = dirs[extent];
    if (try_at(extent, t)) {
      d.t_good = t;
      d.q_good = q_try;
      return;
    }
    d.open = false;
    double h = step_of(extent);
    for (int b = 0; b < opt.bisections; ++b) {
      h *= 0.5;
      if (try_at(extent, d.t_good + h)) {
        d.t_good += h;
        d.q_good = q_try;
      }
    }
  };
  auto finish = [&] {
    for (int k = 0; k < 12; ++k) cluster.extents[k] = dirs[k].t_good;
    cluster.volume = ClusterVolume(cluster.extents);
    return cluster;
  };
  // First the first step of every direction. An axis whose two directions are both blocked there
  // (bisections included) has zero extent on both sides, so the cluster has zero volume whatever
  // the other directions reach: the search stops there (the planner discards it, Algorithm 1,
  // line 15; half of the clusters on the Table I page). The moves of each direction are the same
  // as in a search that sweeps one direction after the other, so every extent, and every volume
  // > 0, is the same too; a zero-volume cluster's extents are those found until it stopped.
  for (int k = 0; k < 12; ++k) {
    dirs[k].q_good = q_robot;
    if (steps_of(k) >= 1) advance(k, step_of(k));
  }
  for (int axis = 0; axis < 6; ++axis) {
    if (dirs[2 * axis].t_good == 0.0 && dirs[2 * axis + 1].t_good == 0.0) return finish();
  }
  for (int k = 0; k < 12; ++k) {
    for (int i = 2; i <= steps_of(k) && dirs[k].open; ++i) advance(k, i * step_of(k));
  }
  return finish();
}

}  // namespace bigrasp
