#include "kinematics/ik.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/pose.h"

namespace bigrasp {

const char* IkStatusName(IkStatus status) {
  switch (status) {
    case IkStatus::kSolved:
      return "solved";
    case IkStatus::kNoConvergence:
      return "no_convergence";
    case IkStatus::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

VecX RandomChainQ(const Chain& chain, Rng& rng) {
  VecX q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) q[i] = rng.Uniform(chain.lower()[i], chain.upper()[i]);
  return q;
}

namespace {

// Position and rotation error of X relative to the target, in A: e = (p_t - p, log(R_t R^T)).
inline Vec6 ErrorOf(const Pose& X_target, const Pose& X) { return PoseErrorInA(X_target, X); }

inline void RandomInto(const Chain& chain, Rng& rng, VecX* q) {
  for (int i = 0; i < chain.dof(); ++i) (*q)[i] = rng.Uniform(chain.lower()[i], chain.upper()[i]);
}

}  // namespace

IkResult SolveIk(const Chain& chain, const Pose& X_AB_target, const IkOptions& opt, Rng& rng,
                 ChainWorkspace& ws, VecX* q_inout) {
  IkResult result;
  const int n = chain.dof();
  if (!X_AB_target.matrix().allFinite() || q_inout->size() != n) {
    result.status = IkStatus::kInvalidInput;
    return result;
  }
  if (n == 0) {  // nothing to move: solved iff the fixed pose matches
    const Pose X = ChainForward(chain, *q_inout, ws);
    result.iterations = 1;
    result.position_error = TranslationDistance(X, X_AB_target);
    result.rotation_error = RotationAngle(X, X_AB_target);
    result.status = result.position_error <= opt.tol_position && result.rotation_error <= opt.tol_rotation
                        ? IkStatus::kSolved
                        : IkStatus::kNoConvergence;
    return result;
  }
  const VecX& lo = chain.lower();
  const VecX& hi = chain.upper();
  VecX& q = *q_inout;
  Mat6X& J = ws.J;
  if (J.cols() != n) J.resize(6, n);
  VecX& dq = ws.dq;
  if (dq.size() != n) dq.resize(n);
  VecX& q_best = ws.q_best;
  if (q_best.size() != n) q_best.resize(n);

  const double w = opt.rotation_weight;
  // Per-axis error weights: position in m, rotation scaled to m-equivalents.
  Vec6 wt;
  wt << 1, 1, 1, w, w, w;
  const double tol_p2 = opt.tol_position * opt.tol_position;
  const double tol_r2 = opt.tol_rotation * opt.tol_rotation;

  if (opt.use_start) {
    for (int i = 0; i < n; ++i) q[i] = std::clamp(q[i], lo[i], hi[i]);
  } else {
    RandomInto(chain, rng, &q);
  }
  double best_cost = std::numeric_limits<double>::infinity();
  double best_p = 0, best_r = 0;
  int attempt_iter = 0;
  double attempt_best = std::numeric_limits<double>::infinity();
  int since_improve = 0;
  result.attempts = 1;

  for (int it = 0; it < opt.max_iterations; ++it) {
    Pose X;
    ChainJacobian(chain, q, ws, &J, &X);
    const Vec6 e = ErrorOf(X_AB_target, X);
    const double ep2 = e.head<3>().squaredNorm();
    const double er2 = e.tail<3>().squaredNorm();
    const Vec6 ew = e.cwiseProduct(wt);
    const double cost = ew.squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      q_best = q;
      best_p = std::sqrt(ep2);
      best_r = std::sqrt(er2);
    }
    result.iterations = it + 1;
    if (ep2 <= tol_p2 && er2 <= tol_r2) {
      q_best = q;
      best_p = std::sqrt(ep2);
      best_r = std::sqrt(er2);
      result.status = IkStatus::kSolved;
      break;
    }
    // Restart on stagnation or when the attempt's budget is used up.
    if (cost < 0.99 * attempt_best) {
      attempt_best = cost;
      since_improve = 0;
    } else {
      ++since_improve;
    }
    if (++attempt_iter >= opt.iterations_per_attempt || since_improve >= 8) {
      if (opt.max_attempts > 0 && result.attempts >= opt.max_attempts) break;  // no restart left
      RandomInto(chain, rng, &q);
      attempt_iter = 0;
      attempt_best = std::numeric_limits<double>::infinity();
      since_improve = 0;
      ++result.attempts;
      continue;
    }
    // Weighted Jacobian rows.
    for (int r = 3; r < 6; ++r) J.row(r) *= w;
    // Levenberg-Marquardt with error-dependent damping (Sugihara 2011): lambda = E + lambda_min.
    const double lambda = std::clamp(0.5 * cost + opt.damping_min, opt.damping_min, opt.damping_max);
    // Two passes: the second one freezes joints that sit on a limit and push outwards.
    for (int pass = 0; pass < 2; ++pass) {
      Mat6 A;
      A.noalias() = J * J.transpose();
      A.diagonal().array() += lambda;
      const Vec6 y = A.llt().solve(ew);
      dq.noalias() = J.transpose() * y;
      bool blocked = false;
      for (int i = 0; i < n; ++i) {
        const bool at_lo = q[i] <= lo[i] + 1e-12 && dq[i] < 0;
        const bool at_hi = q[i] >= hi[i] - 1e-12 && dq[i] > 0;
        if (at_lo || at_hi) {
          J.col(i).setZero();
          blocked = true;
        }
      }
      if (!blocked) break;
    }
    for (int i = 0; i < n; ++i) q[i] = std::clamp(q[i] + dq[i], lo[i], hi[i]);
  }
  q = q_best;
  result.position_error = best_p;
  result.rotation_error = best_r;
  return result;
}

}  // namespace bigrasp
