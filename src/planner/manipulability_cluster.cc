#include "planner/manipulability_cluster.h"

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
  VecX q_good(q_robot.size()), q_try(q_robot.size());
  for (int axis = 0; axis < 6; ++axis) {
    const bool rot = axis >= 3;
    const double step = rot ? opt.step_rotation : opt.step_translation;
    const double max = rot ? opt.max_rotation : opt.max_translation;
    const int n_steps = static_cast<int>(std::floor(max / step + 1e-9));
    for (int sign = -1; sign <= 1; sign += 2) {
      const int extent = 2 * axis + (sign > 0 ? 1 : 0);
      double t_good = 0.0;
      auto try_at = [&](double t) {
        Vec6 twist = Vec6::Zero();
        twist[axis] = sign * t;
        q_try = q_good;  // continue from the last good configuration (a continuous path)
        ++cluster.steps;
        const bool ok = ResolveArmsForCenterOfArms(chains, X_OL, X_OR, MoveLocal(X_OC, twist),
                                                   opt.resolve, ws, &q_try) &&
                        (!feasible || feasible(q_try));
        if (observe) observe(ClusterTrial{extent, t_good, t, &q_good, ok ? &q_try : nullptr});
        return ok;
      };
      q_good = q_robot;
      bool blocked = false;
      for (int i = 1; i <= n_steps; ++i) {
        if (!try_at(i * step)) {
          blocked = true;
          break;
        }
        t_good = i * step;
        q_good = q_try;
      }
      if (blocked) {
        double h = step;
        for (int b = 0; b < opt.bisections; ++b) {
          h *= 0.5;
          if (try_at(t_good + h)) {
            t_good += h;
            q_good = q_try;
          }
        }
      }
      cluster.extents[extent] = t_good;
    }
  }
  cluster.volume = ClusterVolume(cluster.extents);
  return cluster;
}

}  // namespace bigrasp
