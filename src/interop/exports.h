// The grasp database in the formats other tools read (docs/exports.md): ACRONYM-style HDF5 (one file
// per object), BimanGrasp / DexGraspNet-style arrays (.npz per object) and MoveIt grasps (YAML,
// moveit_msgs/Grasp per hand plus the arms' joint vector). Every export reads the grasps through
// GraspDb::ReadColumns (one snapshot per object) and writes one file per object with grasps into
// `dir` (created if missing), named after the object (SafeFileStem).
//
// Frames (docs/notation.md): metres; every pose is X_O*: a frame in the object frame O (the mesh
// file's frame scaled by the object's scale, z-up as the mesh is); L / R the grasp frames of the
// robot profile (z = approach into the object), C the Center of Arms, B the robot base.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "db/grasp_db.h"
#include "kinematics/robot_profile.h"

namespace bigrasp::interop {

struct ExportOptions {
  std::optional<std::string> object;       ///< only this object (default: every object with grasps)
  std::string protocol = "dexgraspbench";  ///< the physics verdicts exported (when the db has them)
  /// MoveIt: the object pose X_BO in the robot base frame; when set, each grasp pose is also given
  /// in B (frame_id = the profile's base link).
  std::optional<Pose> X_BO;
  double approach_distance = 0.10;  ///< MoveIt pre_grasp_approach / post_grasp_retreat desired_distance (m)
  double approach_min_distance = 0.05;
};

struct ExportedFile {
  std::string object;
  std::string path;
  int64_t grasps = 0;
};

/// ACRONYM / GraspGen layout (HDF5): grasps/transforms (= the left hand's, N x 4 x 4),
/// grasps/transforms_left, grasps/transforms_right, grasps/center_of_arms,
/// grasps/qualities/flex/object_in_gripper (int64: the physics verdict, 1 held, 0 dropped, -1 not
/// simulated), grasps/qualities/{epsilon, manip_left, manip_right, cluster_volume}, grasps/joints
/// with grasps/joint_names, grasps/contacts/*, object/file, object/scale, object/name. Needs
/// libhdf5 (BIGRASP_HAVE_HDF5); throws Error otherwise, and for a file that cannot be written.
std::vector<ExportedFile> ExportAcronym(const db::GraspDb& db, const std::string& dir, const ExportOptions& options);

/// BimanGrasp / DexGraspNet style, one .npz per object (numpy.load reads it without pickles):
/// qpos_left / qpos_right (N x (6 + hand joints)) with qpos_left_names / qpos_right_names
/// ("WRJTx", "WRJTy", "WRJTz", "WRJRx", "WRJRy", "WRJRz", then the hand's joints: the hand's root
/// link's translation and x-y-z Euler angles in O, R = Rz Ry Rx, as DexGraspNet places its hand),
/// root_pose_left / right and root_link_left / right (that pose as N x 4 x 4, the link's name),
/// hand_pose_left / hand_pose_right (the grasp frames, N x 4 x 4), scale, arm_joints (N x 14) with arm_joint_names, epsilon, holds, grasp_id. The hand
/// and arm joints are the profile's (which stored joints belong to which hand).
std::vector<ExportedFile> ExportBimanGrasp(const db::GraspDb& db, const RobotProfile& profile, const std::string& dir,
                                           const ExportOptions& options);

/// MoveIt: one YAML document per grasp (a stream per object): two moveit_msgs/Grasp entries (left,
/// right: grasp_pose = the pose of the arm's tip link, the end effector's parent, in O;
/// pre_grasp_posture = the open hand, grasp_posture = the stored closed hand, approach along the
/// grasp frame's z, grasp_quality = epsilon) and the arms' joint vector (the profile's arms chain).
std::vector<ExportedFile> ExportMoveit(const db::GraspDb& db, const RobotProfile& profile, const std::string& dir,
                                       const ExportOptions& options);

/// A file name made from an object name (the exports' and db report's files): [A-Za-z0-9._-] kept,
/// every other byte '_', at most 80 characters, never empty, never starting with '.'. `taken` holds
/// the names handed out so far (lower case: the folder may be copied to a case-insensitive file
/// system); a clash gets "-<id>" appended. Adds the result to `taken`.
std::string SafeFileStem(const std::string& name, int64_t id, std::vector<std::string>* taken);

/// The root link of one hand: the hand link whose parent is not a hand link (first in tree order).
int HandRootLink(const RobotProfile& profile, Side side);

/// The moving joints of one hand (their child link is one of the hand's links), in joint order.
std::vector<std::string> HandJointNames(const RobotProfile& profile, Side side);

}  // namespace bigrasp::interop
