// RobotProfile: the JSON file (schemas/robot_profile.schema.json) that tells bigrasp which links of
// a URDF are the base, the Center of Arms, the arms and the hands. Loading it loads the URDF,
// validates every name and computes content hashes for provenance.
//
// Frames: B = URDF root link (= base_link, required), C = center_of_arms_link frame,
// L / R = left / right grasp frame (link + fixed offset X_KG from the profile; z = approach
// direction into the object, y = the axis the fingers wrap around, x = y cross z).
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"
#include "kinematics/chain.h"
#include "kinematics/robot_model.h"

namespace bigrasp {

enum class Side { kLeft = 0, kRight = 1 };
const char* SideName(Side side);  // "left" / "right"

/// How the joints of one finger group move when one of its links touches the object
/// (docs/hand_closing.md, "coupling").
///  - kAdaptive: every kinematic branch from the palm closes on its own; a touching link stops its
///    own joint and the joints between it and the palm; the other branches and the distal joints
///    keep moving at their mimic ratios (underactuated / compliant hands, parallel grippers).
///  - kRigid: a touching link stops the actuated joints that move it, together with every joint
///    (mimic followers included) that they drive (rigid linkages).
enum class FingerCoupling { kAdaptive, kRigid };
const char* FingerCouplingName(FingerCoupling coupling);  // "adaptive" / "rigid"

struct FingerSpec {
  std::string name;
  FingerCoupling coupling = FingerCoupling::kAdaptive;  ///< profile "coupling", default adaptive
  std::vector<std::string> joints;  ///< Actuated joints of this finger (close together).
  std::vector<int> q_indices;       ///< Their indices into robot q (filled at load).
  std::vector<double> open;         ///< Joint values of the open hand (rad or m), per joint.
  std::vector<double> closed;       ///< Joint values of the fully closed finger, per joint.
};

struct HandSpec {
  std::string grasp_link;           ///< Link the grasp frame is fixed to.
  int grasp_link_index = -1;
  Pose X_KG = Pose::Identity();     ///< Grasp frame in that link's frame (from xyz + rpy).
  std::vector<FingerSpec> fingers;
  std::vector<std::string> links;   ///< The hand's links (palm + fingers).
  std::vector<int> link_indices;
  /// Hand joints held at a fixed value whatever the fingers do (profile "held_joints": abduction /
  /// spread joints whose motion does not close the hand): actuated joints, with their q indices.
  /// Their <mimic> followers follow them. Set by OpenHandsQ and SetHandClosure.
  std::vector<std::pair<std::string, double>> held;
  std::vector<int> held_q_indices;
  /// No finger group: a palm-only (rigid) hand; it grasps by pressing its palm (palm candidates).
  bool palm_only() const { return fingers.empty(); }
  /// m: medial spheres with a larger radius cannot be grasped by this hand.
  double max_grasp_radius = 0.0;
};

struct ArmSpec {
  std::string root_link;  ///< First link of the arm (on the torso side).
  std::string tip_link;   ///< Last link of the arm (the hand's mount / grasp link).
};

/// Most actuated joints one arm (Center of Arms to a grasp frame) may have: bigrasp plans for arms
/// of 6-7 DoF (a torso joint or two on top is fine); the IK, the Jacobians and the manipulability
/// cost grow with the DoF, and a URDF chain of thousands of joints would plan for hours.
constexpr int kMaxArmDof = 32;

class RobotProfile {
 public:
  /// Loads and validates a profile. The URDF path in the profile is relative to the profile file's
  /// folder (never to the current directory); package_paths (optional) and srdf too. Throws Error
  /// with messages like "load profile 'x.json': hand 'left' names link 'foo' which is not in
  /// 'robot.urdf'", and for an arm of more than kMaxArmDof DoF. Files outside the profile's folder
  /// (a `..` path, meshes elsewhere) are allowed and listed in warnings().
  static RobotProfile Load(const std::string& profile_path);

  /// One line each, "profile '<path>': <what> '<file>' is outside the profile's folder '<dir>'"
  /// for the URDF and SRDF, one line for all URDF meshes outside it (their count and the first);
  /// the CLI prints them as warnings (robot info/check, plan, reach build, query).
  const std::vector<std::string>& warnings() const { return warnings_; }

  const std::string& name() const { return name_; }
  const std::string& profile_path() const { return profile_path_; }  ///< Absolute.
  const std::string& urdf_path() const { return model_->urdf_path(); }
  const std::string& srdf_path() const { return srdf_path_; }  ///< Absolute, or empty.
  const std::string& profile_sha256() const { return profile_sha256_; }
  const std::string& urdf_sha256() const { return urdf_sha256_; }
  const RobotModel& model() const { return *model_; }

  const std::string& base_link() const { return base_link_; }
  const std::string& center_of_arms_link() const { return center_of_arms_link_; }
  const ArmSpec& arm(Side side) const { return arms_[static_cast<int>(side)]; }
  const HandSpec& hand(Side side) const { return hands_[static_cast<int>(side)]; }

  /// 14-DoF-style chain from the left grasp frame (A = L) to the right grasp frame (B = R):
  /// ChainForward gives X_LR.
  Chain ArmsChain() const;
  /// Base link (A = B) to the Center of Arms link (B = C): X_BC.
  Chain BaseChain() const;
  /// Center of Arms (A = C) to the grasp frame of `side` (B = L or R): X_CL / X_CR.
  Chain ArmChain(Side side) const;

  /// Grasp frame pose in the base frame from full-robot link poses X_BK (RobotModel FK output).
  Pose X_BG(Side side, const std::vector<Pose>& X_BK) const;
  /// Grasp frame pose in the base frame at robot configuration q (allocates).
  Pose X_BG(Side side, const VecX& q) const;
  /// Where a grasp places the robot: its base B in the object frame O from the stored left grasp
  /// frame X_OL and the link poses X_BK of the stored joints, X_OB = X_OL X_BL^-1. The one
  /// derivation, used by the planner's check, the re-check and the grasp pictures.
  Pose BaseInObject(const Pose& X_OL, const std::vector<Pose>& X_BK) const;

  /// Robot configuration with every finger of both hands open and all other joints at ZeroQ().
  VecX OpenHandsQ() const;
  /// The one rule for a stored joint map (a grasp record's `joints`, a solved configuration) ->
  /// robot configuration, used by the query, its whole-body solve and the grasp pictures:
  /// start from OpenHandsQ() (the reference configuration ZeroQ(), both hands at their open
  /// values), set every named joint (actuated joints in the returned q; a <mimic> joint whose value
  /// differs from its formula becomes an override in *overrides, RobotModel::SplitJointValues).
  /// Joints the map does not name keep the open-hands value. A name that is not a moving joint of
  /// the robot is an error: Error "<source>: stored joint '<name>' is not a moving joint of robot
  /// '<robot>'" (the first such name in map order; `source` names the record, e.g. its database).
  VecX ConfigurationFromJoints(const std::map<std::string, double>& joints, const std::string& source,
                               JointOverrides* overrides) const;
  /// Sets the fingers of `side` to open + t * (closed - open), t in [0, 1], in q_robot, and its
  /// held joints to their values.
  void SetHandClosure(Side side, double t, VecX* q_robot) const;

  /// The profile's "lenient": upstream URDF defects were skipped when loading (RobotModel::
  /// LoadOptions); what was skipped, one line each (empty if nothing or not lenient).
  bool lenient() const { return lenient_; }
  const std::vector<std::string>& skipped() const { return skipped_; }

  /// Link pairs (i < j, link indices) that collision checking ignores: adjacent links (parent /
  /// child through one joint) if collision.ignore_adjacent, plus profile ignore_pairs, plus the
  /// SRDF's disable_collisions pairs.
  const std::set<std::pair<int, int>>& ignored_pairs() const { return ignored_pairs_; }
  bool IsIgnoredPair(int link_a, int link_b) const;

  /// Runs the consistency checks of `bigrasp robot info`: every name exists, limits ordered,
  /// FK at zero is finite, the arms chain has at least 6 DoF, finger value ranges inside the joint
  /// limits. Returns human-readable problems (empty = all fine); never throws.
  std::vector<std::string> Check() const;

 private:
  std::string name_, profile_path_, srdf_path_, profile_sha256_, urdf_sha256_;
  std::vector<std::string> warnings_;
  std::shared_ptr<const RobotModel> model_;
  std::string base_link_, center_of_arms_link_;
  ArmSpec arms_[2];
  HandSpec hands_[2];
  std::set<std::pair<int, int>> ignored_pairs_;
  bool lenient_ = false;
  std::vector<std::string> skipped_;
};

}  // namespace bigrasp
