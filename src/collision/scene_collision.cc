#include "collision/scene_collision.h"

#include <algorithm>
#include <utility>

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
SceneCollisionWorkspace::SceneCollisionWorkspace(SceneCollisionWorkspace&&) noexcept = default;

namespace {

// Poses the scene: world frame = the object frame O.
void SetScene(RobotCollisionState& st, const VecX& q_robot, const JointOverrides& overrides, const Pose& X_OB) {
  st.SetConfiguration(q_robot, overrides, X_OB);
  st.SetObjectPose(Pose::Identity());
}

bool Collides(const RobotCollisionState& st, SceneCollision::Mode mode) {
  if (mode == SceneCollision::kAll ? st.RobotObjectCollision() : st.BodyObjectCollision()) return true;
  return mode == SceneCollision::kHeld ? st.HeldSelfCollision() : st.SelfCollision();
}

}  // namespace

bool SceneCollision::InCollision(const VecX& q_robot, const Pose& X_OB, Mode mode,
                                 SceneCollisionWorkspace& ws) const {
  return InCollision(q_robot, JointOverrides{}, X_OB, mode, ws);
}

bool SceneCollision::InCollision(const VecX& q_robot, const JointOverrides& overrides, const Pose& X_OB,
                                 Mode mode, SceneCollisionWorkspace& ws) const {
  RobotCollisionState& st = ws.impl().state;
  SetScene(st, q_robot, overrides, X_OB);
  return Collides(st, mode);
}

std::vector<SceneCollision::Pair> SceneCollision::CollidingPairs(const VecX& q_robot, const JointOverrides& overrides,
                                                                 const Pose& X_OB, Mode mode,
                                                                 SceneCollisionWorkspace& ws) const {
  RobotCollisionState& st = ws.impl().state;
  SetScene(st, q_robot, overrides, X_OB);
  std::vector<Pair> out;
  if (!Collides(st, mode)) return out;  // the common case: no pair lists built
  const RobotModel& model = impl_->robot.robot();
  const int object_body = impl_->robot.object_body();
  // Unique body pairs (min, max), sorted: a link with several shapes may collide more than once.
  auto unique = [](std::vector<CollisionPair> hits) {
    std::vector<std::pair<int, int>> pairs;
    pairs.reserve(hits.size());
    for (const CollisionPair& c : hits) pairs.emplace_back(std::min(c.body_a, c.body_b), std::max(c.body_a, c.body_b));
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    return pairs;
  };
  // The object body is the last body (num_links()): in an object pair it is the second.
  for (const auto& [a, b] : unique(st.ObjectCollisionPairs(/*with_hands=*/mode == kAll)))
    out.push_back({model.link(a == object_body ? b : a).name, "object"});
  for (const auto& [a, b] : unique(st.SelfCollisionPairs(/*within_hands=*/mode != kHeld)))
    out.push_back({model.link(a).name, model.link(b).name});
  return out;
}

}  // namespace bigrasp
