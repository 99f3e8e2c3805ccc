#include "planner/scene_collision.h"

#include "collision/collision.h"
#include "collision/robot_collision.h"

namespace bigrasp {

struct SceneCollision::Impl {
  Impl(const RobotProfile& profile, const TriangleMesh& object_O)
      : object(CollisionGeometry::FromMesh(object_O)),
        robot(RobotCollisionModel::FromProfile(profile, &object, /*separate_hands=*/true)) {}
  CollisionGeometry object;
  RobotCollisionModel robot;
};

struct SceneCollisionWorkspace::Impl {
  explicit Impl(const SceneCollision::Impl& s) : state(s.robot) {}
  RobotCollisionState state;
};

SceneCollision::SceneCollision(const RobotProfile& profile, const TriangleMesh& object_O)
    : impl_(std::make_unique<Impl>(profile, object_O)) {}
SceneCollision::~SceneCollision() = default;
SceneCollision::SceneCollision(SceneCollision&&) noexcept = default;

SceneCollisionWorkspace::SceneCollisionWorkspace(const SceneCollision& scene)
    : impl_(std::make_unique<Impl>(scene.impl())) {}
SceneCollisionWorkspace::~SceneCollisionWorkspace() = default;

bool SceneCollision::InCollision(const VecX& q_robot, const Pose& X_OB, Mode mode,
                                 SceneCollisionWorkspace& ws) const {
  // The world frame of the collision scene is the object frame O.
  RobotCollisionState& st = ws.impl().state;
  st.SetConfiguration(q_robot, X_OB);
  st.SetObjectPose(Pose::Identity());
  if (mode == kAll ? st.RobotObjectCollision() : st.BodyObjectCollision()) return true;
  return mode == kHeld ? st.HeldSelfCollision() : st.SelfCollision();
}

bool SceneCollision::InCollision(const VecX& q_robot, const JointOverrides& overrides, const Pose& X_OB, Mode mode,
                                 SceneCollisionWorkspace& ws) const {
  RobotCollisionState& st = ws.impl().state;
  st.SetConfiguration(q_robot, overrides, X_OB);
  st.SetObjectPose(Pose::Identity());
  if (mode == kAll ? st.RobotObjectCollision() : st.BodyObjectCollision()) return true;
  return mode == kHeld ? st.HeldSelfCollision() : st.SelfCollision();
}

}  // namespace bigrasp
