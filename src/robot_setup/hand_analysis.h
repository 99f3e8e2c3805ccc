// Guessing a hand's profile entry from the URDF (`bigrasp robot init`, docs/robot_setup.md):
// finger groups, open and closed joint values, hand links, the grasp frame G and the largest
// graspable radius.
//
// Frames: T = the arm tip link (the palm the hand hangs from), B = the URDF root link. The grasp
// frame is returned as X_TG: z from the palm toward the point where the closing fingertips
// converge, y the axis the fingers wrap about, x = y cross z. Metres, radians.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"
#include "kinematics/robot_model.h"
#include "robot_setup/link_geometry.h"

namespace bigrasp {

struct FingerGuess {
  std::string name;                  ///< The first actuated joint's name.
  std::vector<int> joints;           ///< Actuated joints (joint indices, tree order).
  std::vector<double> open, closed;  ///< Joint limits chosen as open / closed, per joint.
  bool certain = true;               ///< False if some joint's direction could not be told.
};

struct HandGuess {
  int tip_link = -1;                 ///< T: the palm / arm tip.
  std::vector<int> links;            ///< Hand links in tree order (see AnalyseHand).
  std::vector<FingerGuess> fingers;
  std::vector<int> mimic_joints;     ///< Moving hand joints that follow another joint (not listed).
  std::vector<int> fingertip_links;  ///< Links whose geometry centres are the fingertip points.
  Pose X_TG = Pose::Identity();      ///< Grasp frame in T.
  Vec3 p_TP = Vec3::Zero();          ///< Palm point (centre of the palm links' geometry) in T.
  double aperture_radius = 0.0;      ///< Largest ball the open hand holds (m), before the margin.
  double max_grasp_radius = 0.0;     ///< aperture_radius * (1 - kGraspRadiusMargin).
  std::vector<std::string> notes;    ///< What was guessed and why, one line each.
  std::vector<std::string> problems; ///< Ambiguities (no movable joint, unclassifiable joint).
};

/// Share of the open aperture taken off as a margin for max_grasp_radius: an object exactly as wide as the open hand
/// leaves the fingers no travel and no clearance for the approach.
constexpr double kGraspRadiusMargin = 0.1;

/// Analyses the hand below tip_link (every link in its subtree). q_rest gives the values of all
/// joints outside the hand (ZeroQ). Rules:
///  - palm = tip_link and its descendants through fixed joints; a finger branch starts at each
///    moving joint leaving the palm; its actuated joints form one finger; branches with only mimic
///    joints follow their masters and are not listed.
///  - hand links = tip_link plus every hand link whose subtree holds collision geometry.
///  - fingertip points = centres of the branch links with geometry and no geometric descendant.
///  - open / closed, per actuated joint (the other finger joints at q_rest, then again at the open
///    values found): the limit at which the finger's own fingertips are nearer (mean distance) to
///    the references is closed, the other open. References: the palm point (centre of the palm
///    links' geometry) and the fingertips of other branches that the joint moves too (mimic
///    followers such as the opposite jaw). A joint is uncertain (reported in `problems`) if that
///    distance changes by less than 20% of the fingertip's displacement between the limits.
///  - grasp point g: centroid of the fingertip points at mid closure (every finger joint half-way
///    between open and closed; a single fingertip is paired with the palm point); z from the palm
///    point toward g; y the sum of the actuated revolute finger joints' axes oriented so that
///    closing is a negative rotation about y (the ARMAR-III GCP / PR2 test profile convention),
///    and z x the closing motion for prismatic ones (x = the jaw's closing motion), made
///    orthogonal to z; x = y x z.
///  - aperture: the largest ball centred on the grasp z axis, between g and the outer end of the
///    open fingertips along z, that no hand link's geometry touches with the hand open.
/// Never throws for an unusual hand: problems are reported in the result.
HandGuess AnalyseHand(const RobotModel& model, const LinkGeometry& geometry, int tip_link, const VecX& q_rest);

}  // namespace bigrasp
