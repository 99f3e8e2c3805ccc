#include "planner/manipulability_opt.h"

#include <Eigen/SVD>
#include <array>

#include "core/error.h"
#include "core/pose.h"

namespace bigrasp {

const char* ManipOptimizerName(ManipOptimizer o) {
  return o == ManipOptimizer::kPaper ? "paper" : "nullspace";
}

ManipOptimizer ParseManipOptimizer(const std::string& name) {
  if (name == "paper") return ManipOptimizer::kPaper;
  if (name == "nullspace") return ManipOptimizer::kNullspace;
  Fail("manipulability optimizer '", name, "': unknown; expected 'paper' or 'nullspace'");
}

namespace {

bool Better(const ArmManipulability& cand, const ArmManipulability& cur) {
  return cand.left >= cur.left && cand.right >= cur.right && cand.sum() > cur.sum();
}

// Algorithm 2, lines 1-26.
ManipOptResult OptimizePaper(const BimanualChains& chains, const Pose& X_OL, const Pose& X_OR,
                             const ManipOptOptions& opt, const ConfigPredicate& feasible,
                             BimanualWorkspace& ws, VecX* q_robot) {
  ManipOptResult res;
  res.before = ComputeArmManipulability(chains, *q_robot, ws);
  ArmManipulability best = res.before;
  VecX q_best = *q_robot;  // IK_best
  VecX q_try = *q_robot;
  for (res.iterations = 0; res.iterations < opt.max_iterations;) {
    ++res.iterations;
    const VecX q_iter = q_best;                                   // configuration at p_CoA
    const Pose X_OC = CenterOfArmsInObject(chains, X_OL, q_iter, ws);  // line 1 / line 8 base
    bool moved = false;
    for (int code = 0; code < 729; ++code) {  // line 7: all Delta in {-d, 0, d}^6
      if (code == 364) continue;              // Delta = 0 (all digits 1)
      Vec6 delta;
      int c = code;
      for (int k = 0; k < 6; ++k) {
        delta[k] = (c % 3 - 1) * opt.delta;
        c /= 3;
      }
      q_try = q_iter;
      ++res.evaluations;
      // Lines 8-10: move C, re-solve both arms so the hands stay on p1, p2.
      if (!ResolveArmsForCenterOfArms(chains, X_OL, X_OR, MoveLocal(X_OC, delta), opt.resolve, ws,
                                      &q_try))
        continue;
      const ArmManipulability m = ComputeArmManipulability(chains, q_try, ws);  // lines 11-12
      if (Better(m, best) && (!feasible || feasible(q_try))) {                  // line 13
        best = m;                                                               // lines 14-17
        q_best = q_try;
        moved = true;
      }
    }
    if (!moved) break;  // line 22: Delta_best == 0
  }
  *q_robot = q_best;
  res.after = best;
  return res;
}

// Gradient ascent of m1 + m2 along self-motions of the closed chain (the nullspace of the arms
// Jacobian keeps X_LR, so both hands stay on the object while C moves), with a local IK
// re-projection after each step and the paper's acceptance rule.
ManipOptResult OptimizeNullspace(const BimanualChains& chains, const Pose& X_OL, const Pose& X_OR,
                                 const ManipOptOptions& opt, const ConfigPredicate& feasible,
                                 BimanualWorkspace& ws, VecX* q_robot) {
  ManipOptResult res;
  res.before = ComputeArmManipulability(chains, *q_robot, ws);
  ArmManipulability cur = res.before;
  const Pose X_LR = X_OL.inverse() * X_OR;
  const int n = chains.arms.dof();
  ChainWorkspace ws_arms(chains.arms);
  Mat6X J(6, n);
  VecX q_arms = chains.arms.FromRobotQ(*q_robot);
  VecX grad(n), q_try_arms(n);
  VecX q_fd = *q_robot, q_try = *q_robot;
  IkOptions ik = opt.resolve.ik;
  ik.use_start = true;
  ik.iterations_per_attempt = ik.max_iterations;
  ik.max_attempts = 1;  // a local re-projection: never a random restart (another posture)
  Rng unused(0);
  double step = opt.step;
  for (res.iterations = 0; res.iterations < opt.max_iterations && step >= opt.min_step;) {
    ++res.iterations;
    // Gradient of m1 + m2 with respect to the arms chain variables (central differences).
    for (int i = 0; i < n; ++i) {
      const int qi = chains.arms.q_indices()[i];
      q_fd = *q_robot;
      q_fd[qi] += opt.fd_step;
      const double fp = ComputeArmManipulability(chains, q_fd, ws).sum();
      q_fd[qi] -= 2 * opt.fd_step;
      const double fm = ComputeArmManipulability(chains, q_fd, ws).sum();
      grad[i] = (fp - fm) / (2 * opt.fd_step);
    }
    ChainJacobian(chains.arms, q_arms, ws_arms, &J);
    // Nullspace projection N g = g - J^+ J g, with J^+ from a small 6x6 solve.
    const Mat6 JJt = J * J.transpose() + 1e-9 * Mat6::Identity();
    const VecX Ng = grad - J.transpose() * JJt.ldlt().solve(J * grad);
    const double norm = Ng.norm();
    if (!(norm > 1e-12)) break;
    bool accepted = false;
    while (step >= opt.min_step) {
      q_try_arms = q_arms + (step / norm) * Ng;
      q_try_arms = q_try_arms.cwiseMax(chains.arms.lower()).cwiseMin(chains.arms.upper());
      ++res.evaluations;
      if (SolveIk(chains.arms, X_LR, ik, unused, ws_arms, &q_try_arms).ok()) {
        q_try = *q_robot;
        chains.arms.ToRobotQ(q_try_arms, &q_try);
        const ArmManipulability m = ComputeArmManipulability(chains, q_try, ws);
        if (Better(m, cur) && (!feasible || feasible(q_try))) {
          cur = m;
          *q_robot = q_try;
          q_arms = q_try_arms;
          accepted = true;
          step *= 1.5;
          break;
        }
      }
      step *= 0.5;
    }
    if (!accepted) break;
  }
  res.after = cur;
  return res;
}

}  // namespace

ManipOptResult OptimizeManipulability(const BimanualChains& chains, const Pose& X_OL,
                                      const Pose& X_OR, const ManipOptOptions& options,
                                      const ConfigPredicate& feasible, BimanualWorkspace& ws,
                                      VecX* q_robot) {
  if (options.optimizer == ManipOptimizer::kPaper)
    return OptimizePaper(chains, X_OL, X_OR, options, feasible, ws, q_robot);
  return OptimizeNullspace(chains, X_OL, X_OR, options, feasible, ws, q_robot);
}

}  // namespace bigrasp
