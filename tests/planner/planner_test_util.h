#pragma once

#include <string>

#include "core/rng.h"
#include "kinematics/robot_profile.h"
#include "planner/bimanual_kinematics.h"

namespace bigrasp::testing {

inline std::string Armar3Profile() {
  return std::string(BIGRASP_SOURCE_DIR) + "/data/robots/armar3/armar3.json";
}

/// A random bimanual configuration: arms within limits, object frame = left grasp frame (X_OL =
/// identity), X_OR = FK of the arms chain.
struct RandomBimanual {
  VecX q_robot;
  Pose X_OL, X_OR;
};
inline RandomBimanual MakeRandomBimanual(const RobotProfile& profile, const BimanualChains& chains,
                                         Rng& rng) {
  RandomBimanual r;
  r.q_robot = profile.OpenHandsQ();
  VecX q_arms = RandomChainQ(chains.arms, rng);
  // Stay away from the limits so that small C motions are feasible.
  q_arms = 0.5 * (q_arms + chains.arms.MidQ());
  chains.arms.ToRobotQ(q_arms, &r.q_robot);
  ChainWorkspace ws(chains.arms);
  r.X_OL = Pose::Identity();
  r.X_OR = ChainForward(chains.arms, q_arms, ws);
  return r;
}

}  // namespace bigrasp::testing
