// The robot-object collision scene: a whole robot configuration against one object and against
// itself. The one scene of the project: the planner uses it for Algorithm 1 line 9 and the
// feasibility of Algorithm 2 moves and cluster steps, the query for the final whole-body check of
// --solve and the placement verification (docs/query.md). Built on RobotCollisionModel
// (collision/robot_collision.h, FCL inside) once per (robot, object); queries are const and
// thread-safe with one SceneCollisionWorkspace per thread, and allocate nothing but the pairs
// they report (the workspace holds the FK buffer and the collision world state).
//
// Frames: O object frame (the scene's world frame; the object sits at the identity), B robot base,
// K link frames. Every query takes the base pose X_OB; a caller with the object pose X_BO passes
// X_BO.inverse(). Touching counts as collision (collision/collision.h). The object mesh is a
// surface: a link entirely inside a closed object without touching its surface is not reported.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {

class SceneCollisionWorkspace;

class SceneCollision {
 public:
  enum Mode {
    kAll,       ///< every link vs the object, and robot self-collision
    kBodyOnly,  ///< like kAll but the hands' links (profile `hands.*.links`) are not checked
                ///< against the object (they hold it: closed fingers touch it at their contacts)
    kHeld,      ///< like kBodyOnly, and pairs of two links of the same hand are not checked either
                ///< (a closed hand's fingers close independently and may fold into each other)
  };
  /// Loads the robot's collision meshes. Throws Error if one cannot be loaded. `profile` must
  /// outlive this object.
  SceneCollision(const RobotProfile& profile, const TriangleMesh& object_O);
  ~SceneCollision();
  SceneCollision(SceneCollision&&) noexcept;

  /// True if, at robot configuration q_robot (size model.num_q()) with the robot base at X_OB, a
  /// link touches or penetrates the object, or two links that the profile does not ignore
  /// (adjacent links, ignore_pairs, SRDF disables) touch or penetrate each other; `mode` leaves
  /// some pairs out.
  bool InCollision(const VecX& q_robot, const Pose& X_OB, Mode mode, SceneCollisionWorkspace& ws) const;
  /// The same with per-joint overrides (decoupled <mimic> finger joints of closed hands).
  bool InCollision(const VecX& q_robot, const JointOverrides& overrides, const Pose& X_OB, Mode mode,
                   SceneCollisionWorkspace& ws) const;

  struct Pair {
    std::string a, b;  ///< Link names; b = "object" for a link vs the object. Self pairs: a's link index < b's.
  };
  /// Every colliding pair that `mode` checks, each body pair once: link-object pairs first, then
  /// self pairs, both in ascending link index order. Empty iff InCollision is false.
  std::vector<Pair> CollidingPairs(const VecX& q_robot, const JointOverrides& overrides, const Pose& X_OB,
                                   Mode mode, SceneCollisionWorkspace& ws) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Per-thread query state of one SceneCollision (which must outlive it).
class SceneCollisionWorkspace {
 public:
  explicit SceneCollisionWorkspace(const SceneCollision& scene);
  ~SceneCollisionWorkspace();
  SceneCollisionWorkspace(SceneCollisionWorkspace&&) noexcept;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp
