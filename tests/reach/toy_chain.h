// A small analytic 3-joint chain for reach tests (no robot needed):
// X_AB = Rz(q0) * Tx(0.4) * Ry(q1) * Tx(0.3) * Rx(q2), q in [-2, 2]^3.
#pragma once

#include "core/rng.h"
#include "core/types.h"
#include "reach/reach_map.h"

namespace bigrasp::testing {

inline Pose ToyChainPose(const Vec3& q) {
  Pose X = Pose::Identity();
  X.rotate(Eigen::AngleAxisd(q[0], Vec3::UnitZ()));
  X.translate(Vec3(0.4, 0, 0));
  X.rotate(Eigen::AngleAxisd(q[1], Vec3::UnitY()));
  X.translate(Vec3(0.3, 0, 0));
  X.rotate(Eigen::AngleAxisd(q[2], Vec3::UnitX()));
  return X;
}

inline Vec3 ToyChainRandomQ(Rng& rng) {
  return Vec3(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(-2, 2));
}

/// Sampler factory; rejects samples with q0 > reject_above (none by default).
inline PoseSamplerFactory ToyChainSampler(double reject_above = 10.0) {
  return [reject_above]() -> PoseSampler {
    return [reject_above](Rng& rng, Pose* X_AB) {
      const Vec3 q = ToyChainRandomQ(rng);
      if (q[0] > reject_above) return false;
      *X_AB = ToyChainPose(q);
      return true;
    };
  };
}

inline ReachGrid ToyGrid() {
  ReachGrid g;
  g.lower = Vec3::Constant(-0.75);
  g.upper = Vec3::Constant(0.75);
  g.cell_size = 0.05;
  g.orientation_divisions = 4;
  return g;
}

}  // namespace bigrasp::testing
