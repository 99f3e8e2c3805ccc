// The two kinematic parts of a bimanual grasp (paper Sec. II): the arms chain L -> R through the
// Center of Arms C, and each arm as a chain C -> L, C -> R. With both grasp frames fixed on the
// object (X_OL, X_OR in the object frame O), the free motion of the closed chain is a motion of C:
// X_OC = X_OL * X_CL(q_left)^-1. This file holds the shared machinery of Algorithm 2 and the
// manipulability clusters: re-solving each arm so that its hand stays on its grasp while C moves.
#pragma once

#include <functional>

#include "core/rng.h"
#include "core/types.h"
#include "kinematics/chain.h"
#include "kinematics/ik.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {

struct BimanualChains {
  Chain arms;   ///< A = L (left grasp frame), B = R (right grasp frame): X_LR.
  Chain left;   ///< A = C, B = L: X_CL.
  Chain right;  ///< A = C, B = R: X_CR.
  static BimanualChains FromProfile(const RobotProfile& profile);
};

/// Per-thread scratch for the bimanual routines (no allocation in the loops).
struct BimanualWorkspace {
  explicit BimanualWorkspace(const BimanualChains& chains);
  ChainWorkspace ws_left, ws_right;
  Mat6X J_left, J_right;
  VecX q_left, q_right, q_left_try, q_right_try;
};

/// Yoshikawa manipulabilities (eq. 1) of both arms at q_robot.
struct ArmManipulability {
  double left = 0.0;
  double right = 0.0;
  double sum() const { return left + right; }
};
ArmManipulability ComputeArmManipulability(const BimanualChains& chains, const VecX& q_robot,
                                           BimanualWorkspace& ws);

/// X_OC of the Center of Arms in the object frame, given the left grasp pose and q_robot.
Pose CenterOfArmsInObject(const BimanualChains& chains, const Pose& X_OL, const VecX& q_robot,
                          BimanualWorkspace& ws);

/// Options of the local arm re-solve ("MoveJointToPose" of Algorithm 2).
/// The local re-solve's IK: 40 iterations in one attempt.
inline IkOptions ArmResolveIkDefaults() {
  IkOptions o;
  o.max_iterations = 40;
  o.iterations_per_attempt = 40;
  return o;
}

struct ArmResolveOptions {
  /// use_start is forced true and max_attempts 1 (local solve: no random restart, so a step that
  /// stalls fails instead of jumping to another posture of the arm).
  IkOptions ik = ArmResolveIkDefaults();
};

/// Moves the Center of Arms to X_OC_new while both hands stay at X_OL, X_OR: solves each arm chain
/// locally from its current values in *q_robot. On success writes the arms' new values into
/// *q_robot and returns true; on failure (IK did not converge within limits) leaves *q_robot
/// unchanged and returns false. Deterministic (no random restarts: IkOptions::max_attempts = 1; a
/// solution is reached by damped least-squares steps from the current arm joints).
bool ResolveArmsForCenterOfArms(const BimanualChains& chains, const Pose& X_OL, const Pose& X_OR,
                                const Pose& X_OC_new, const ArmResolveOptions& options,
                                BimanualWorkspace& ws, VecX* q_robot);

/// A predicate on a full robot configuration (e.g. "free of collision"); empty = always true.
using ConfigPredicate = std::function<bool(const VecX& q_robot)>;

}  // namespace bigrasp
