// Collision checks of a whole robot configuration against one object and against itself, for
// Algorithm 1 line 9 and the feasibility of Algorithm 2 moves and cluster steps. Built on the
// collision layer (FCL); built once per (robot, object), queries are thread-safe with one
// workspace per thread.
#pragma once

#include <memory>

#include "core/types.h"
#include "geometry/mesh.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {

class SceneCollisionWorkspace;

class SceneCollision {
 public:
  enum Mode {
    kAll,       ///< every link vs the object, and robot self-collision
    kBodyOnly,  ///< like kAll but the hands' links are not checked against the object (they hold it)
    kHeld,      ///< like kBodyOnly, and pairs of links of the same hand are not checked either (a
                ///< closed hand's fingers close independently and may fold into each other)
  };
  SceneCollision(const RobotProfile& profile, const TriangleMesh& object_O);
  ~SceneCollision();
  SceneCollision(SceneCollision&&) noexcept;

  /// True if, at robot configuration q_robot with the robot base at X_OB (base frame B in the
  /// object frame O), a link touches or penetrates the object, or two links that the profile does
  /// not ignore touch or penetrate each other.
  bool InCollision(const VecX& q_robot, const Pose& X_OB, Mode mode, SceneCollisionWorkspace& ws) const;
  /// The same with per-joint overrides (decoupled <mimic> finger joints of closed hands).
  bool InCollision(const VecX& q_robot, const JointOverrides& overrides, const Pose& X_OB, Mode mode,
                   SceneCollisionWorkspace& ws) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class SceneCollisionWorkspace {
 public:
  explicit SceneCollisionWorkspace(const SceneCollision& scene);
  ~SceneCollisionWorkspace();
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp
