// Finding the two arms of a URDF tree and telling left from right (`bigrasp robot init`,
// docs/robot_setup.md).
//
// Vocabulary (link indices of a RobotModel):
//  - a link "carries motion" below it if its subtree holds a moving (non-fixed) joint;
//  - a branching link has at least two child subtrees that carry motion;
//  - an arm candidate is the serial chain that leaves a branching link through one such child:
//    walk down while exactly one child subtree carries motion; the walk ends at the first
//    branching link (the hand: its moving joints fan out into fingers) or where no moving joint
//    follows (a hand without fingers, a "palm-only" hand; or a foot). Its degrees of freedom are
//    the actuated (non-mimic) joints passed. Candidates have min..max DoF.
//  - a foot: a chain whose end carries a foot name (sole, foot, ankle, toe, heel, leg, knee) or,
//    for a chain without moving joints below it, whose end touches the ground plane of the zero
//    pose (its geometry reaches within 5 mm of the lowest point of the robot's geometry).
// Frames: positions in the root link frame B at RobotModel::ZeroQ(). Metres.
#pragma once

#include <string>
#include <vector>

#include "kinematics/robot_model.h"
#include "robot_setup/link_geometry.h"

namespace bigrasp {

struct ArmCandidate {
  int branch_link = -1;      ///< The branching link the chain leaves (Center of Arms candidate).
  int root_link = -1;        ///< First link after branch_link.
  int last_joint_link = -1;  ///< Child link of the chain's last moving joint.
  int hand_link = -1;        ///< The branching link that ends the chain (hand base).
  /// Arm tip = hand mount: walking from last_joint_link to hand_link (fixed joints only), the
  /// first link with more than one child joint (where the palm, finger bases and tool frames
  /// separate); hand_link if none before it.
  int tip_link = -1;
  std::vector<int> joints;  ///< Actuated joints of the chain, root to tip (joint indices).
  /// No moving joint follows the chain: its hand has no fingers (hand_link = the link after the
  /// last moving joint; tip_link as above, or the leaf at the end of its fixed links).
  bool palm_only = false;
  /// Why the chain ends in a foot (FootCue), "" if it does not.
  std::string foot;
  std::string Describe(const RobotModel& model) const;  ///< "root -> tip (7 DoF, leaves C)"
};

struct ArmSearch {
  std::vector<ArmCandidate> arms;  ///< Candidates in tree order.
  /// Serial chains leaving branching links that are not candidates, with the reason, e.g.
  /// "torso_lift_link -> head_tilt_link: 2 DoF (need 6-7)". For error messages.
  std::vector<std::string> rejected;
};

/// All arm candidates with min_dof..max_dof actuated joints, fingered and palm-only ones. A chain
/// whose hand subtree contains another candidate (a torso carrying two arms) is not itself a
/// candidate. With `geometry`, each candidate's `foot` is set (FootCue).
ArmSearch FindArmCandidates(const RobotModel& model, int min_dof = 6, int max_dof = 7,
                            const LinkGeometry* geometry = nullptr);

/// Why the chain ending at `end_link` (its subtree is the hand or the foot) is a foot, or "":
///  - a token of a link name in the chain or below end_link, or of `extra_names` (an SRDF group or
///    end effector name), is one of sole, foot, feet, ankle, toe, toes, heel, leg, legs, knee;
///  - or, when `no_moving_below`, the geometry below end_link reaches within kGroundTouch of the
///    lowest point of the robot's geometry at ZeroQ (along -z of the root frame B).
/// `chain_links` are the chain's links (root to end), for the name cue.
std::string FootCue(const RobotModel& model, const LinkGeometry& geometry, const std::vector<int>& chain_links,
                    int end_link, bool no_moving_below, const std::vector<std::string>& extra_names = {});
constexpr double kGroundTouch = 0.005;  ///< m

/// Which candidate is the left arm. Cues: names (tokens l/left vs r/right in the chain's link and
/// joint names, split at '_', '-', digits and lower-to-upper case changes) and geometry (the chain's
/// mean link position at ZeroQ: larger y in B = left, the ROS convention; conclusive only when the
/// two arms are separated mainly along y: |dy| >= 0.5 |d|).
struct SideDecision {
  int left = 0, right = 1;  ///< Indices into the two candidates passed.
  bool certain = true;      ///< False if the cues disagree or none is conclusive.
  std::string names_cue;    ///< What the names say, e.g. "'l_...' vs 'r_...' tokens: first is left".
  std::string geometry_cue; ///< What the geometry says.
  std::string decision;     ///< Which cue decided and why.
};
SideDecision DecideSides(const RobotModel& model, const ArmCandidate& a, const ArmCandidate& b);

/// +1 if a name's tokens say left (l, left, lft), -1 right (r, right, rgt), 0 neither or both.
int NameSideCue(const std::string& name);

}  // namespace bigrasp
