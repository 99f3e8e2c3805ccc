#include "collision/robot_collision.h"

#include <array>
#include <map>
#include <string>

#include "core/error.h"
#include "geometry/mesh_io.h"
#include "kinematics/robot_model.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {

RobotCollisionModel::RobotCollisionModel(const RobotModel& model,
                                         const std::set<std::pair<int, int>>& ignored_link_pairs,
                                         const CollisionGeometry* object,
                                         const std::set<int>& hand_links, const std::set<int>& second_hand_links)
    : model_(&model) {
  std::map<std::pair<std::string, std::array<double, 3>>, CollisionGeometry> meshes;
  for (int k = 0; k < model.num_links(); ++k) {
    const Link& link = model.link(k);
    const int group = hand_links.count(k) ? kHandGroup : second_hand_links.count(k) ? kSecondHandGroup : kRobotGroup;
    for (const Shape& s : link.collision) {
      switch (s.type) {
        case Shape::Type::kBox:
          world_.AddShape(CollisionGeometry::Box(s.box_size), k, group, s.X_KS);
          break;
        case Shape::Type::kCylinder:
          world_.AddShape(CollisionGeometry::Cylinder(s.radius, s.length), k, group, s.X_KS);
          break;
        case Shape::Type::kSphere:
          world_.AddShape(CollisionGeometry::Sphere(s.radius), k, group, s.X_KS);
          break;
        case Shape::Type::kMesh: {
          const auto key = std::make_pair(s.mesh_path, std::array<double, 3>{s.mesh_scale.x(), s.mesh_scale.y(),
                                                                              s.mesh_scale.z()});
          auto it = meshes.find(key);
          if (it == meshes.end()) {
            TriangleMesh mesh = LoadMesh(s.mesh_path);
            for (Vec3& v : mesh.vertices) v = v.cwiseProduct(s.mesh_scale);
            it = meshes.emplace(key, CollisionGeometry::FromMesh(mesh)).first;
          }
          world_.AddShape(it->second, k, group, s.X_KS);
          break;
        }
      }
    }
    if (!link.collision.empty()) ++num_colliding_links_;
  }
  for (const auto& p : ignored_link_pairs) world_.IgnorePair(p.first, p.second);
  if (object) {
    object_body_ = model.num_links();
    world_.AddShape(*object, object_body_, kObjectGroup);
  }
}

RobotCollisionModel RobotCollisionModel::FromProfile(const RobotProfile& profile, const CollisionGeometry* object,
                                                     bool separate_hands) {
  std::set<int> left, right;
  if (separate_hands) {
    for (int k : profile.hand(Side::kLeft).link_indices) left.insert(k);
    for (int k : profile.hand(Side::kRight).link_indices) right.insert(k);
  }
  return RobotCollisionModel(profile.model(), profile.ignored_pairs(), object, left, right);
}

RobotCollisionState::RobotCollisionState(const RobotCollisionModel& model)
    : model_(&model), state_(model.world()) {
  X_W_body_.assign(std::max(model.world().num_bodies(), model.robot().num_links()), Pose::Identity());
}

void RobotCollisionState::SetConfiguration(const VecX& q, const Pose& X_WB) {
  const RobotModel& robot = model_->robot();
  if (q.size() != robot.num_q())
    Fail("robot collision: configuration has ", q.size(), " entries; robot '", robot.name(), "' has ",
         robot.num_q(), " actuated joints");
  robot.ForwardKinematics(q, &X_BK_);
  for (int k = 0; k < robot.num_links(); ++k) X_W_body_[k] = X_WB * X_BK_[k];
  state_.SetPoses(X_W_body_);
}

void RobotCollisionState::SetConfiguration(const VecX& q, const JointOverrides& overrides, const Pose& X_WB) {
  if (overrides.empty()) return SetConfiguration(q, X_WB);
  const RobotModel& robot = model_->robot();
  if (q.size() != robot.num_q())
    Fail("robot collision: configuration has ", q.size(), " entries; robot '", robot.name(), "' has ",
         robot.num_q(), " actuated joints");
  robot.ForwardKinematics(q, overrides, &X_BK_);
  for (int k = 0; k < robot.num_links(); ++k) X_W_body_[k] = X_WB * X_BK_[k];
  state_.SetPoses(X_W_body_);
}

void RobotCollisionState::SetObjectPose(const Pose& X_WO) {
  if (!model_->has_object()) return;
  X_W_body_[model_->object_body()] = X_WO;
  state_.SetBodyPose(model_->object_body(), X_WO);
}

namespace {
constexpr int kR = RobotCollisionModel::kRobotGroup;
constexpr int kH = RobotCollisionModel::kHandGroup;
constexpr int kO = RobotCollisionModel::kObjectGroup;
constexpr int kH2 = RobotCollisionModel::kSecondHandGroup;
// Self-collision filters: across groups (the "held" set), then within each hand.
const CollisionFilter kAcross[] = {CollisionFilter::SelfCollision(kR), CollisionFilter::Between(kR, kH),
                                   CollisionFilter::Between(kR, kH2), CollisionFilter::Between(kH, kH2)};
const CollisionFilter kWithinHands[] = {CollisionFilter::SelfCollision(kH), CollisionFilter::SelfCollision(kH2)};
}  // namespace

bool RobotCollisionState::SelfCollision(CollisionPair* first) const {
  if (HeldSelfCollision(first)) return true;
  for (const CollisionFilter& f : kWithinHands)
    if (state_.AnyCollision(f, first)) return true;
  return false;
}

bool RobotCollisionState::HeldSelfCollision(CollisionPair* first) const {
  for (const CollisionFilter& f : kAcross)
    if (state_.AnyCollision(f, first)) return true;
  return false;
}

bool RobotCollisionState::RobotObjectCollision(CollisionPair* first) const {
  if (!model_->has_object()) return false;
  return state_.AnyCollision(CollisionFilter::Between(kR, kO), first) ||
         state_.AnyCollision(CollisionFilter::Between(kH, kO), first) ||
         state_.AnyCollision(CollisionFilter::Between(kH2, kO), first);
}

bool RobotCollisionState::BodyObjectCollision(CollisionPair* first) const {
  if (!model_->has_object()) return false;
  return state_.AnyCollision(CollisionFilter::Between(kR, kO), first);
}

std::vector<CollisionPair> RobotCollisionState::ObjectCollisionPairs(bool with_hands) const {
  std::vector<CollisionPair> out;
  if (!model_->has_object()) return out;
  out = state_.AllCollisions(CollisionFilter::Between(kR, kO));
  if (!with_hands) return out;
  for (int hand : {kH, kH2}) {
    const auto more = state_.AllCollisions(CollisionFilter::Between(hand, kO));
    out.insert(out.end(), more.begin(), more.end());
  }
  return out;
}

std::vector<CollisionPair> RobotCollisionState::SelfCollisionPairs(bool within_hands) const {
  std::vector<CollisionPair> out;
  for (const CollisionFilter& f : kAcross) {
    const auto more = state_.AllCollisions(f);
    out.insert(out.end(), more.begin(), more.end());
  }
  if (!within_hands) return out;
  for (const CollisionFilter& f : kWithinHands) {
    const auto more = state_.AllCollisions(f);
    out.insert(out.end(), more.begin(), more.end());
  }
  return out;
}

}  // namespace bigrasp
