// Converters between the planner's grasps and the database's records (both ways).
#pragma once

#include <cstdint>

#include "db/records.h"
#include "kinematics/chain.h"
#include "kinematics/robot_profile.h"
#include "planner/planner.h"

namespace bigrasp::pipeline {

/// The database record of a planned grasp (run_id, object_id as given; id 0). joints holds every
/// arms-chain joint, every profile finger joint and every hand joint as closed (mimic joints
/// included, so that forward kinematics of the stored joints reproduces the contacts).
db::GraspRecord ToRecord(const BimanualGrasp& g, const RobotProfile& profile, const Chain& arms,
                         int64_t run_id, int64_t object_id);

/// The planner grasp a record stores: poses, q_robot and joint_overrides (from the joints by
/// name; joints the robot does not have throw Error naming them), hand_joints, contacts (link
/// names resolved), epsilon and GWS volume (force_closure = epsilon > 0), manipulabilities
/// (manip; manip_before is not stored and equals manip) and the cluster. ToRecord(FromRecord(r))
/// == r for records ToRecord wrote (ids aside).
BimanualGrasp FromRecord(const db::GraspRecord& r, const RobotProfile& profile, const Chain& arms);

}  // namespace bigrasp::pipeline
