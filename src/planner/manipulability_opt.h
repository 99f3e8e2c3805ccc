// Algorithm 2 of the paper (OptimizeManipulability) and a faster alternative.
//
// Both keep the grasp frames fixed on the object (X_OL, X_OR in the object frame O) and move the
// Center of Arms C; they maximise the arms' Yoshikawa manipulabilities m1 (C -> L) and m2 (C -> R)
// and accept a new configuration only if m1' >= m1, m2' >= m2 and m1' + m2' > m1 + m2 (line 13).
#pragma once

#include "planner/bimanual_kinematics.h"

namespace bigrasp {

enum class ManipOptimizer {
  kPaper,     ///< Algorithm 2 as written: all 3^6 moves of C by +-delta per iteration.
  kNullspace  ///< Gradient ascent of m1 + m2 in the nullspace of the 14-DoF arms Jacobian.
};
const char* ManipOptimizerName(ManipOptimizer o);
ManipOptimizer ParseManipOptimizer(const std::string& name);  ///< "paper" | "nullspace"

struct ManipOptOptions {
  ManipOptimizer optimizer = ManipOptimizer::kNullspace;
  /// Paper: the step delta of C's motion, the same number in m and rad (the paper's choice "to
  /// preserve readability"); MoveCartesianPose moves C in its own axes.
  double delta = 0.01;
  /// Paper: iteration budget (the paper's TimeOut(), made an iteration count for determinism).
  int max_iterations = 30;
  /// Nullspace: initial step length (rad of joint motion) and minimum before stopping.
  double step = 0.2;
  double min_step = 1e-3;
  /// Finite-difference step for the manipulability gradient (rad).
  double fd_step = 1e-5;
  ArmResolveOptions resolve;
};

struct ManipOptResult {
  ArmManipulability before, after;
  int iterations = 0;
  int evaluations = 0;  ///< Candidate configurations evaluated (each: two local IK solves).
};

/// Optimises *q_robot (arms joints only) in place. The result always has both hands at X_OL, X_OR
/// within the IK tolerance of options.resolve and satisfies `feasible` (checked on every accepted
/// move; the input configuration is assumed feasible).
ManipOptResult OptimizeManipulability(const BimanualChains& chains, const Pose& X_OL,
                                      const Pose& X_OR, const ManipOptOptions& options,
                                      const ConfigPredicate& feasible, BimanualWorkspace& ws,
                                      VecX* q_robot);

}  // namespace bigrasp
