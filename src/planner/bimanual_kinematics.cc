#include "planner/bimanual_kinematics.h"

#include "kinematics/manipulability.h"

namespace bigrasp {

BimanualChains BimanualChains::FromProfile(const RobotProfile& profile) {
  return BimanualChains{profile.ArmsChain(), profile.ArmChain(Side::kLeft),
                        profile.ArmChain(Side::kRight)};
}

BimanualWorkspace::BimanualWorkspace(const BimanualChains& chains)
    : ws_left(chains.left),
      ws_right(chains.right),
      J_left(6, chains.left.dof()),
      J_right(6, chains.right.dof()),
      q_left(chains.left.dof()),
      q_right(chains.right.dof()),
      q_left_try(chains.left.dof()),
      q_right_try(chains.right.dof()) {}

ArmManipulability ComputeArmManipulability(const BimanualChains& chains, const VecX& q_robot,
                                           BimanualWorkspace& ws) {
  chains.left.FromRobotQ(q_robot, &ws.q_left);
  chains.right.FromRobotQ(q_robot, &ws.q_right);
  ChainJacobian(chains.left, ws.q_left, ws.ws_left, &ws.J_left);
  ChainJacobian(chains.right, ws.q_right, ws.ws_right, &ws.J_right);
  return {YoshikawaManipulability(ws.J_left), YoshikawaManipulability(ws.J_right)};
}

Pose CenterOfArmsInObject(const BimanualChains& chains, const Pose& X_OL, const VecX& q_robot,
                          BimanualWorkspace& ws) {
  chains.left.FromRobotQ(q_robot, &ws.q_left);
  const Pose X_CL = ChainForward(chains.left, ws.q_left, ws.ws_left);
  return X_OL * X_CL.inverse();
}

bool ResolveArmsForCenterOfArms(const BimanualChains& chains, const Pose& X_OL, const Pose& X_OR,
                                const Pose& X_OC_new, const ArmResolveOptions& options,
                                BimanualWorkspace& ws, VecX* q_robot) {
  IkOptions ik = options.ik;
  ik.use_start = true;
  ik.iterations_per_attempt = ik.max_iterations;
  ik.max_attempts = 1;  // local: a stalled attempt fails rather than restarting at random
  Rng unused(0);
  const Pose X_CO = X_OC_new.inverse();
  chains.left.FromRobotQ(*q_robot, &ws.q_left_try);
  if (!SolveIk(chains.left, X_CO * X_OL, ik, unused, ws.ws_left, &ws.q_left_try).ok()) return false;
  chains.right.FromRobotQ(*q_robot, &ws.q_right_try);
  if (!SolveIk(chains.right, X_CO * X_OR, ik, unused, ws.ws_right, &ws.q_right_try).ok()) return false;
  chains.left.ToRobotQ(ws.q_left_try, q_robot);
  chains.right.ToRobotQ(ws.q_right_try, q_robot);
  return true;
}

}  // namespace bigrasp
