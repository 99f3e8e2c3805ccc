// Link pairs that self-collision checking can skip, computed the way MoveIt's Setup Assistant
// does (docs/robot_setup.md):
//  - Adjacent: links of one rigid body (connected by fixed joints only), or of two rigid bodies
//    joined by a moving joint, directly or through rigid bodies without collision geometry;
//  - Default: in collision in the default configuration (ZeroQ with open hands) and, when there are
//    samples, in at least `default_min_share` of them; a pair that collides at the default pose
//    but rarely elsewhere (an arm hanging against a thigh) is a collision of that pose, not of the
//    design: it stays checked and is listed in CollisionSetupResult::posed_default;
//  - Always: in collision in at least `always_share` of `num_samples` configurations drawn
//    uniformly within the joint limits (deterministic: sample i draws from Rng::ForStream(seed, i)).
//    Only the joints the planner moves are drawn (CollisionSetupRobot::sampled_q: arms, hands,
//    robot-pose chain); the others (legs, head) stay at the default configuration;
//  - Never (only with `never_colliding`): in collision in none of the samples. A heuristic: a pair
//    that collides rarely may have been missed by the samples.
// Only links with collision geometry take part. Pairs kept from an input SRDF are not re-tested.
// Unlike MoveIt, a pair with one link on each arm (arm subtrees from their root links, hands
// included) is never disabled as Default or Always: a default pose with the arms touching is a
// bad pose, not a design contact, and a bimanual planner must see the arms collide. Such pairs
// are listed in CollisionSetupResult::cross_arm_default.
// Touching counts as collision (collision/collision.h).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"
#include "kinematics/robot_model.h"
#include "robot_setup/link_geometry.h"

namespace bigrasp {

enum class DisableReason { kAdjacent, kDefault, kAlways, kNever, kKept };
/// SRDF reason words: "Adjacent", "Default", "Always", "Never"; kKept: "Kept" (from the input).
const char* DisableReasonName(DisableReason reason);

struct DisabledLinkPair {
  int link_a = -1, link_b = -1;  ///< Link indices, link_a < link_b.
  DisableReason reason = DisableReason::kAdjacent;
  double collision_share = 0.0;  ///< Share of the samples in which the pair collided.
};

struct CollisionSetupOptions {
  int num_samples = 5000;
  double always_share = 0.95;
  double default_min_share = 0.5;
  bool never_colliding = false;
  uint64_t seed = 1;
};

struct CollisionSetupResult {
  std::vector<DisabledLinkPair> pairs;  ///< Sorted by (link_a, link_b).
  int num_geometry_links = 0;
  int num_link_pairs = 0;  ///< Pairs of links with geometry.
  int num_samples = 0;
  /// Share of the samples free of self-collision when only parent/child pairs are skipped (a
  /// profile's ignore_adjacent alone) and when all `pairs` are skipped (in-sample).
  double free_share_parent_child = 0.0;
  double free_share_after = 0.0;
  /// Like free_share_after with the finger joints of the samples set to open (what a planner that
  /// keeps the hands open sees); equal to it without open_hands.
  double free_share_after_hands_open = 0.0;
  /// Pairs across the two arms in collision in the default configuration (left enabled).
  std::vector<DisabledLinkPair> cross_arm_default;
  /// Other pairs in collision in the default configuration but in fewer than default_min_share of
  /// the samples (left enabled).
  std::vector<DisabledLinkPair> posed_default;
  int num_sampled_joints = 0;  ///< q entries drawn per sample
  double seconds_adjacent_default = 0.0, seconds_sampling = 0.0;
  int Count(DisableReason reason) const;
};

/// What the collision setup knows about the robot besides its model.
struct CollisionSetupRobot {
  VecX q_default;  ///< The default configuration (size model.num_q()).
  /// Link index pairs disabled by an input SRDF (reported as kKept, not re-tested).
  std::vector<std::pair<int, int>> kept;
  /// Per link: 0 or 1 for the links of the two arms (hands included), -1 elsewhere; empty: no arms.
  std::vector<int> arm_of_link;
  /// (q index, open value) of every finger joint, for free_share_after_hands_open.
  std::vector<std::pair<int, double>> open_hands;
  /// q indices drawn uniformly in each sample (the joints the planner moves); the others keep
  /// their q_default value. Empty: all joints.
  std::vector<int> sampled_q;
};

/// Computes the disabled pairs. Uses TBB; the result does not depend on the thread count.
CollisionSetupResult ComputeDisabledPairs(const RobotModel& model, const LinkGeometry& geometry,
                                          const CollisionSetupRobot& robot, const CollisionSetupOptions& options);

/// The Adjacent rule alone: pairs (a < b) of links with geometry.
std::vector<std::pair<int, int>> AdjacentLinkPairs(const RobotModel& model, const LinkGeometry& geometry);

}  // namespace bigrasp
