// Inverse kinematics for a Chain: damped least squares (Levenberg-Marquardt) on the geometric
// Jacobian, joint limits enforced by projection (clamping) after every step, random restarts
// uniformly within the limits from a seeded Rng, and an ITERATION budget (never wall clock), so
// results are deterministic for a given seed.
#pragma once

#include <cstdint>

#include "core/rng.h"
#include "core/types.h"
#include "kinematics/chain.h"

namespace bigrasp {

enum class IkStatus {
  kSolved,          ///< Within tolerance and within limits.
  kNoConvergence,   ///< Iteration or attempt budget used up; q_inout holds the best found.
  kInvalidInput,    ///< Target not finite or start configuration of the wrong size.
};
const char* IkStatusName(IkStatus status);

struct IkOptions {
  double tol_position = 1e-4;     ///< m: |p_target - p| must be <= this.
  double tol_rotation = 1e-3;     ///< rad: rotation angle between target and actual.
  int max_iterations = 2000;      ///< Total iteration budget over all attempts.
  /// An attempt ends after this many iterations, or after 8 iterations without a 1 % decrease of
  /// the weighted cost (stagnation), whichever comes first; the next attempt restarts from a random
  /// configuration within the limits.
  int iterations_per_attempt = 60;
  /// At most this many attempts (0 = no limit but max_iterations). 1 = a local solve: only the
  /// attempt from the start configuration, no random restart, so a solution found is the one that
  /// continues from *q_inout (with use_start); when it ends unsolved the result is kNoConvergence.
  int max_attempts = 0;
  /// Scale of the rotation error relative to position in the step (m per rad). Rotation errors
  /// are multiplied by this so position and rotation have comparable weight.
  double rotation_weight = 0.2;
  double damping_min = 1e-6;  ///< Levenberg-Marquardt damping bounds (m^2).
  double damping_max = 1e2;
  /// If true the first attempt starts at *q_inout; otherwise it starts at a random configuration.
  bool use_start = true;
};

struct IkResult {
  IkStatus status = IkStatus::kNoConvergence;
  int iterations = 0;  ///< Iterations used (all attempts).
  int attempts = 0;    ///< 1 + number of restarts.
  double position_error = 0.0;  ///< m, of the returned configuration.
  double rotation_error = 0.0;  ///< rad.
  bool ok() const { return status == IkStatus::kSolved; }
};

/// Solves ChainForward(chain, q) == X_AB_target. *q_inout: start configuration (size chain.dof())
/// in, solution (or best found, always within limits) out. Draws restarts from `rng`.
/// Allocation-free given a workspace for this chain. A 0-DoF chain is kSolved iff its fixed pose
/// is within tolerance of the target. Thread-safe for distinct (rng, ws, q_inout).
IkResult SolveIk(const Chain& chain, const Pose& X_AB_target, const IkOptions& options, Rng& rng,
                 ChainWorkspace& ws, VecX* q_inout);

/// A configuration uniformly within the chain's limits (size chain.dof()).
VecX RandomChainQ(const Chain& chain, Rng& rng);

}  // namespace bigrasp
