// Robot self-collision and robot-vs-object checks for a full robot configuration, built from a
// RobotModel's per-link URDF collision shapes (meshes loaded through the geometry layer).
//
// Bodies: body index = link index of the RobotModel (group kRobotGroup); the optional object is
// body num_links() (group kObjectGroup). Frames: W world, B robot root link (RobotModel frame),
// K link frames, O object frame. Touching counts as collision (collision/collision.h).
#pragma once

#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "collision/collision.h"
#include "core/types.h"
#include "kinematics/robot_model.h"

namespace bigrasp {

class RobotModel;
class RobotProfile;

class RobotCollisionModel {
 public:
  static constexpr int kRobotGroup = 0;
  static constexpr int kObjectGroup = 1;
  static constexpr int kHandGroup = 2;  ///< robot links listed in `hand_links` (they may hold the object)
  static constexpr int kSecondHandGroup = 3;  ///< links listed in `second_hand_links` (the other hand)

  /// Shapes of every link's <collision> elements (box, cylinder, sphere; meshes via LoadMesh with
  /// the URDF scale; one mesh file is loaded once). Self-collision ignores `ignored_link_pairs`
  /// (link index pairs, any order). object: the grasped object's geometry in its frame O, or null.
  /// Throws bigrasp::Error if a mesh cannot be loaded. `model` must outlive this object.
  /// `hand_links`: links put in kHandGroup instead of kRobotGroup, so that BodyObjectCollision can
  /// leave them out (self-collision covers both groups).
  /// `second_hand_links`: the other hand's links, in kSecondHandGroup (HeldSelfCollision skips pairs
  /// within one hand).
  RobotCollisionModel(const RobotModel& model, const std::set<std::pair<int, int>>& ignored_link_pairs,
                      const CollisionGeometry* object = nullptr, const std::set<int>& hand_links = {},
                      const std::set<int>& second_hand_links = {});
  /// Same with the profile's ignored pairs (adjacent links, profile ignore_pairs, SRDF disables);
  /// with `separate_hands`, the left hand's profile links go in kHandGroup, the right hand's in
  /// kSecondHandGroup.
  static RobotCollisionModel FromProfile(const RobotProfile& profile, const CollisionGeometry* object = nullptr,
                                         bool separate_hands = false);

  const RobotModel& robot() const { return *model_; }
  const CollisionWorld& world() const { return world_; }
  bool has_object() const { return object_body_ >= 0; }
  int object_body() const { return object_body_; }  ///< -1 without object
  /// Links with at least one collision shape.
  int num_colliding_links() const { return num_colliding_links_; }

 private:
  const RobotModel* model_;
  CollisionWorld world_;
  int object_body_ = -1;
  int num_colliding_links_ = 0;
};

/// Per-thread query state (FK buffer + collision world state). The model must outlive it.
class RobotCollisionState {
 public:
  explicit RobotCollisionState(const RobotCollisionModel& model);

  /// Robot configuration q (size robot().num_q()) with the robot root link at X_WB in the world.
  void SetConfiguration(const VecX& q, const Pose& X_WB = Pose::Identity());
  /// The same with per-joint overrides (decoupled <mimic> finger joints; RobotModel::ForwardKinematics).
  void SetConfiguration(const VecX& q, const JointOverrides& overrides, const Pose& X_WB);
  /// Object pose X_WO (no-op without object).
  void SetObjectPose(const Pose& X_WO);

  /// Any collision between two robot links that are not an ignored pair.
  bool SelfCollision(CollisionPair* first = nullptr) const;
  /// Any collision between a robot link and the object (false without object).
  bool RobotObjectCollision(CollisionPair* first = nullptr) const;
  /// Like RobotObjectCollision but without the hand links (the hands holding the object).
  bool BodyObjectCollision(CollisionPair* first = nullptr) const;
  /// Like SelfCollision but without pairs of two links of the same hand: a closed hand's fingers
  /// close independently of each other (docs/hand_closing.md), so one that missed the object may
  /// fold into another or into the palm; a real finger would stop there.
  bool HeldSelfCollision(CollisionPair* first = nullptr) const;
  /// All colliding link-object pairs (body_a / body_b = link index or object_body()), for
  /// diagnostics; the hand links' pairs too when `with_hands`. Empty without object.
  std::vector<CollisionPair> ObjectCollisionPairs(bool with_hands = true) const;
  /// All colliding self pairs (body = link indices), for diagnostics; without pairs within one hand
  /// when `within_hands` is false.
  std::vector<CollisionPair> SelfCollisionPairs(bool within_hands = true) const;

 private:
  const RobotCollisionModel* model_;
  CollisionWorldState state_;
  std::vector<Pose> X_BK_;
  std::vector<Pose> X_W_body_;
};

}  // namespace bigrasp
