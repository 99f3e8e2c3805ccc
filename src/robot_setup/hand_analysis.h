// Guessing a hand's profile entry from the URDF (`bigrasp robot init`, docs/robot_setup.md):
// finger groups, open and closed joint values, held (abduction) joints, hand links, the grasp
// frame G and the largest graspable radius; for a hand without finger joints (palm-only) the palm
// face it presses with.
//
// Frames: T = the arm tip link (the palm the hand hangs from), B = the URDF root link. The grasp
// frame is returned as X_TG: z from the palm toward the point where the closing fingertips
// converge (palm-only: the palm face's outward normal), y the axis the fingers wrap about (palm-only:
// the palm's long axis), x = y cross z. Metres, radians.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/types.h"
#include "kinematics/robot_model.h"
#include "robot_setup/link_geometry.h"

namespace bigrasp {

struct FingerGuess {
  std::string name;                  ///< The first actuated joint's name.
  std::vector<int> joints;           ///< Actuated joints (joint indices, tree order).
  std::vector<double> open, closed;  ///< Joint values chosen as open / closed, per joint.
  bool certain = true;               ///< False if some joint's direction could not be told.
};

struct HandGuess {
  int tip_link = -1;                 ///< T: the palm / arm tip.
  std::vector<int> links;            ///< Hand links in tree order (see AnalyseHand).
  std::vector<FingerGuess> fingers;  ///< Empty for a palm-only hand.
  /// Abduction joints held at a neutral value (joint index, value): profile "held_joints".
  std::vector<std::pair<int, double>> held;
  std::vector<int> mimic_joints;     ///< Moving hand joints that follow another joint (not listed).
  std::vector<int> fingertip_links;  ///< Links whose geometry centres are the fingertip points.
  bool palm_only = false;            ///< No moving joint in the hand: it presses its palm.
  Pose X_TG = Pose::Identity();      ///< Grasp frame in T.
  Vec3 p_TP = Vec3::Zero();          ///< Palm point (centre of the palm links' geometry) in T.
  double aperture_radius = 0.0;      ///< Largest ball the open hand holds (m), before the margin.
  double max_grasp_radius = 0.0;     ///< aperture_radius * (1 - kGraspRadiusMargin); palm-only: see below.
  std::vector<std::string> notes;    ///< What was guessed and why, one line each.
  std::vector<std::string> problems; ///< Ambiguities (unclassifiable joint, no palm geometry).
};

/// Share of the open aperture taken off as a margin for max_grasp_radius: an object exactly as wide as the open hand
/// leaves the fingers no travel and no clearance for the approach.
constexpr double kGraspRadiusMargin = 0.1;
/// A revolute hand joint whose axis lies within this angle of the hand's approach direction turns
/// its finger about the approach (spread / abduction): it does not close the hand and is held.
constexpr double kAbductionAxisDeg = 30.0;
/// A palm-only hand's max_grasp_radius: this share of the palm face's smaller width (it only sets
/// the narrowest object two palms squeeze: twice it, the palm candidates' min_width).
constexpr double kPalmOnlyRadiusShare = 0.25;

/// Analyses the hand below tip_link (every link in its subtree). q_rest gives the values of all
/// joints outside the hand (ZeroQ). `facing_B`: a point in B (the other hand at q_rest) that a
/// palm-only hand's palm faces. Rules (docs/robot_setup.md, "Hands"):
///  - palm = tip_link and its descendants through fixed joints; a finger branch starts at each
///    moving joint leaving the palm; its actuated joints form one finger; branches with only mimic
///    joints follow their masters and are not listed. A "drive" joint whose own branch has no
///    geometry (a virtual joint) is a finger too: it closes the links of its mimic followers.
///  - hand links = tip_link plus every hand link whose subtree holds collision geometry.
///  - fingertip points = centres of the branch links with geometry and no geometric descendant.
///  - each joint's range: its limits, narrowed to the values at which its mimic followers move
///    (inside their own limits) when it is a drive joint or its limits span more than 2 pi.
///    Analysis FK clamps followers into their limits as the hand model does.
///  - abduction: a revolute (not continuous) joint that turns geometry about an axis within kAbductionAxisDeg of
///    the approach (palm point -> fingertip centroid at rest) is held at 0 (clamped into its range).
///  - open / closed, per joint (the other finger joints at q_rest, then again at the open values
///    found): the end of its range at which the finger's own fingertips are nearer (mean distance)
///    to the references is closed. References: the palm point and the fingertips of other branches
///    that the joint moves too (mimic followers such as the opposite jaw); for a prismatic joint
///    with such followers only those (the aperture between the jaws). Uncertain if that distance
///    changes by less than 20% of the fingertip's displacement; then the aperture rule decides:
///    the summed distances between the geometry the joint moves and the hand geometry it moves
///    toward or away from (pairs whose distance changes by at least a quarter of the motion).
///    Still undecided: a problem.
///  - grasp point g: centroid of the fingertip points at mid closure (a single fingertip is paired
///    with the palm point); z from the palm point toward g; y the sum of the actuated revolute
///    finger joints' axes (a drive joint: its followers' in its first branch) oriented so that
///    closing is a negative rotation about y, z x the closing motion for prismatic ones, made
///    orthogonal to z; x = y x z.
///  - aperture: the largest ball centred on the grasp z axis, between g and the outer end of the
///    open fingertips along z, that no hand link's geometry touches with the hand open.
///  - palm-only (no moving joint in the hand): principal axes of the hand geometry; z = the
///    thinnest axis, signed toward facing_B; G's origin where z's line through the geometry centre
///    leaves the palm surface; y = the longest axis; max_grasp_radius = kPalmOnlyRadiusShare x the
///    palm face's smaller width.
/// Never throws for an unusual hand: problems are reported in the result.
HandGuess AnalyseHand(const RobotModel& model, const LinkGeometry& geometry, int tip_link, const VecX& q_rest,
                      const Vec3& facing_B = Vec3::Zero());

}  // namespace bigrasp
