// `bigrasp robot check`: does a robot profile work for bimanual grasp planning? Closes each hand on
// test cylinders and boxes at its grasp frame, both hands on a test bar (force closure), and samples
// configurations for self-collision; turns what goes wrong into plain-word warnings
// (docs/robot_setup.md, "robot check").
//
// Frames: G grasp frame (z approach, y the axis the fingers wrap about), O test object frame.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"
#include "grasp/hand_closing.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {

struct RobotCheckOptions {
  /// Test object sizes as fractions of the hand's max_grasp_radius: cylinders of that radius
  /// (axis along G's y) and cubes of that half-size, centred on G's origin.
  std::vector<double> sizes = {0.3, 0.5, 0.7, 1.0};
  /// Random configurations (the joints the planner moves uniform in their limits: arms chain and
  /// robot-pose chain; hands open; the rest at zero) checked for self-collision; 0 = skip.
  int self_collision_samples = 2000;
  uint64_t seed = 1;
  int threads = 0;  ///< 0 = all cores
};

/// One hand closed on one test object.
struct HandTrial {
  std::string object;      ///< e.g. "cylinder r 12.0 mm"
  TriangleMesh mesh_O;     ///< the test object (O = G at zero back-off)
  Pose X_OG = Pose::Identity();
  bool usable = false;     ///< the open hand is free of the object at some back-off (planner's ladder)
  double backoff = 0.0;    ///< m
  ClosingResult closing;
  std::vector<std::string> fingers;  ///< fingers (branch root links) with a contact
};

struct HandCheck {
  Side side = Side::kLeft;
  /// A palm-only hand (no finger): its trials press the palm on test cubes (no closing).
  bool palm_only = false;
  double max_grasp_radius = 0.0;
  int fingers = 0;  ///< kinematic branches from the palm with collision geometry
  std::vector<HandTrial> trials;
  int best_contacts = 0, best_fingers = 0;  ///< over the trials
  /// Nearest approach of any finger surface to G's y axis over the whole closing motion (m), and
  /// the z (in G) where it happens: where the closing fingertips converge.
  double nearest_axis_distance = 0.0, converge_z = 0.0;
  /// Per finger group: the fingers move away from G's y axis when closing.
  std::vector<std::string> swapped_groups;
};

struct RobotCheckReport {
  HandCheck hands[2];
  /// Both hands on a test bar (cylinder along O's x, radius 0.6 max_grasp_radius, hands 0.3 m apart,
  /// approaching from opposite sides): contacts, force closure and epsilon about the bar's centre.
  TriangleMesh bar_O;
  /// With a palm-only hand the two-hand test is a box squeezed between the palms (PlacePalm on
  /// opposite faces), not a bar closed on.
  bool bar_is_box = false;
  Pose X_OL = Pose::Identity(), X_OR = Pose::Identity();
  bool bar_usable = false;
  ClosingResult bar_closing[2];
  bool bar_force_closure = false;
  double bar_epsilon = 0.0;
  /// Self-collision at the default pose (zero, hands open) and over random samples.
  std::vector<std::pair<std::string, std::string>> default_pose_pairs;
  int samples = 0, samples_colliding = 0;
  int sampled_joints = 0;  ///< joints drawn per sample: the arms chain and the robot-pose chain
  std::vector<std::pair<std::pair<std::string, std::string>, int>> worst_pairs;  ///< most frequent first
  std::vector<std::string> warnings;  ///< plain words, one line each
  bool ok = false;                    ///< every pass criterion met (docs/robot_setup.md)
};

/// Runs every check. Throws Error only for a profile whose hand model cannot be built.
RobotCheckReport CheckRobot(const RobotProfile& profile, const RobotCheckOptions& options = {});

}  // namespace bigrasp
