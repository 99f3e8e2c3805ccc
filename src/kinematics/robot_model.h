// RobotModel: an immutable kinematic tree loaded from a URDF (urdfdom is a private dependency).
//
// Frames and units (docs/notation.md, docs/kinematics.md):
//  - Every link K has its URDF link frame. FK returns X_BK: the pose of link K in the frame of the
//    URDF's ROOT link (called B: the robot profile requires its base_link to be that root link).
//  - A joint j with parent link P and child link K: X_PK(value) = X_PJ * Motion(axis_J, value),
//    where X_PJ is the URDF <origin> and Motion is a rotation about axis_J by value (rad) for
//    revolute/continuous joints, a translation along axis_J by value (m) for prismatic joints and
//    the identity for fixed joints. axis_J is a unit vector in the joint frame J.
//  - Metres, radians.
//
// Joint vector q: one entry per ACTUATED joint (revolute, continuous or prismatic and not a
// <mimic>), in tree order (depth-first from the root; siblings in urdfdom order, i.e. sorted by
// joint name). A mimic joint
// takes value = multiplier * q[master] + offset (mimics of mimics are resolved to the actuated
// root of the mimic chain). Limits: URDF lower/upper; continuous joints get [-kContinuousLimit,
// +kContinuousLimit] (= [-pi, pi]).
#pragma once

#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/types.h"

namespace bigrasp {

/// Joint range given to URDF `continuous` joints (rad): [-pi, pi] covers every rotation once.
constexpr double kContinuousLimit = M_PI;

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };
const char* JointTypeName(JointType type);

/// A collision or visual primitive attached to a link. Shape frame S is given in link frame K.
struct Shape {
  enum class Type { kBox, kCylinder, kSphere, kMesh };
  Type type = Type::kBox;
  Vec3 box_size = Vec3::Zero();  ///< kBox: full side lengths along S's x, y, z (m); centred at S.
  double radius = 0.0;           ///< kCylinder / kSphere radius (m).
  double length = 0.0;           ///< kCylinder: full length along S's z axis, centred at S (m).
  std::string mesh_path;         ///< kMesh: absolute, existing file (checked at load time).
  Vec3 mesh_scale = Vec3::Ones();  ///< kMesh: per-axis scale applied to the file's vertices.
  Pose X_KS = Pose::Identity();  ///< Pose of the shape frame S in the link frame K.
};
const char* ShapeTypeName(Shape::Type type);

struct Link {
  std::string name;
  int parent_joint = -1;  ///< Index into RobotModel::joints(); -1 for the root link.
  int parent_link = -1;   ///< Index into RobotModel::links(); -1 for the root link.
  std::vector<int> child_joints;
  std::vector<Shape> collision;  ///< Empty if the link has no <collision>.
  std::vector<Shape> visual;     ///< Empty if the link has no <visual>.
};

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Pose X_PJ = Pose::Identity();  ///< Joint frame J in the parent link frame P (URDF <origin>).
  Vec3 axis_J = Vec3::UnitX();   ///< Unit axis in J (unused for fixed joints).
  double lower = 0.0;            ///< Limits of the joint's own value (rad or m).
  double upper = 0.0;
  /// For moving joints: the q entry that drives this joint (its own entry for actuated joints, the
  /// master's entry for mimic joints); -1 for fixed joints.
  int q_index = -1;
  bool is_mimic = false;
  double multiplier = 1.0;  ///< value = multiplier * q[q_index] + offset (1 and 0 if actuated).
  double offset = 0.0;

  bool moves() const { return type != JointType::kFixed; }
  bool actuated() const { return moves() && !is_mimic; }
};

/// A value for one joint that replaces what q gives it in forward kinematics: a <mimic> joint that
/// a hand closing decoupled from its master (docs/hand_closing.md, adaptive coupling). `joint`
/// indexes RobotModel::joints(). A grasp stores every finger joint by name (db `joints` JSON); the
/// mimic ones whose value differs from multiplier * master + offset become overrides.
struct JointOverride {
  int joint = -1;
  double value = 0.0;
};
using JointOverrides = std::vector<JointOverride>;

/// Motion of joint frame J's child side for a joint value: rotation about / translation along
/// `axis` (unit, in J). Identity for fixed joints.
Pose JointMotion(JointType type, const Vec3& axis, double value);

class RobotModel {
 public:
  /// Loads a URDF file. `package_paths`: directories searched for `package://NAME/rest` mesh URIs
  /// (NAME is a sub-directory of a search directory); the directories of the environment variable
  /// ROS_PACKAGE_PATH (':'-separated) are searched after them. `file://` URIs are absolute paths;
  /// plain relative mesh paths are relative to the URDF file's directory.
  /// Throws Error (one line, naming the URDF) on: unreadable file, malformed URDF, a mesh file that
  /// does not exist, a mimic joint whose master is missing or fixed, unsupported joint types
  /// (floating, planar).
  static RobotModel LoadUrdf(const std::string& urdf_path,
                             const std::vector<std::string>& package_paths = {});

  /// Upstream defects that MoveIt tolerates with a warning. With `lenient`, a <mimic> whose master
  /// joint does not exist, is fixed or is part of a mimic cycle is dropped (the joint becomes an
  /// actuated joint of its own) and one line per dropped element is appended to *skipped, e.g.
  /// "urdf 'r.urdf': joint 'j2': <mimic joint='ghost'> names a joint that does not exist: mimic
  /// dropped". Without it such a URDF is an error, as for LoadUrdf.
  struct LoadOptions {
    bool lenient = false;
    std::vector<std::string>* skipped = nullptr;
  };
  static RobotModel LoadUrdf(const std::string& urdf_path, const std::vector<std::string>& package_paths,
                             const LoadOptions& options);

  const std::string& name() const { return name_; }
  /// The absolute path of the URDF file this model was loaded from.
  const std::string& urdf_path() const { return urdf_path_; }

  /// Links in tree order: parents before children; index 0 is the root link.
  const std::vector<Link>& links() const { return links_; }
  const Link& link(int index) const { return links_.at(index); }
  int num_links() const { return static_cast<int>(links_.size()); }
  /// Joints in tree order (joint j's parent link has a smaller index than its child link).
  const std::vector<Joint>& joints() const { return joints_; }
  const Joint& joint(int index) const { return joints_.at(index); }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int root_link() const { return 0; }

  /// Index of a link / joint; throws Error "robot 'x.urdf': no link named 'foo'".
  int LinkIndex(const std::string& name) const;
  int JointIndex(const std::string& name) const;
  /// -1 if there is no such link / joint.
  int FindLink(const std::string& name) const;
  int FindJoint(const std::string& name) const;

  /// Number of actuated joints = size of q.
  int num_q() const { return static_cast<int>(q_joints_.size()); }
  /// Names of the actuated joints in q order.
  const std::vector<std::string>& q_names() const { return q_names_; }
  /// Joint index (into joints()) of q entry i.
  int QJoint(int q_index) const { return q_joints_.at(q_index); }
  /// Index into q of an actuated joint; throws Error if the joint is missing or not actuated
  /// (fixed or mimic).
  int QIndex(const std::string& joint_name) const;
  /// Limits of q (size num_q()).
  const VecX& q_lower() const { return q_lower_; }
  const VecX& q_upper() const { return q_upper_; }
  /// The zero configuration clamped into the limits.
  VecX ZeroQ() const;
  /// Mid-range configuration (lower + upper) / 2.
  VecX MidQ() const;
  /// True if lower - tol <= q <= upper + tol for every entry.
  bool WithinLimits(const VecX& q, double tol = 1e-9) const;

  /// Value of joint j (rad or m) given q; 0 for fixed joints.
  double JointValue(int joint, const VecX& q) const;

  /// Pose of every link in the root link frame B. q has size num_q(); X_BK is resized to
  /// num_links() if needed (no allocation when it already has that size). Values outside the
  /// limits are used as given (no clamping).
  void ForwardKinematics(const VecX& q, std::vector<Pose>* X_BK) const;
  /// The same with some joints set to given values (overrides; any moving joint; a later entry for
  /// the same joint wins). Throws Error for an override of a fixed or unknown joint.
  void ForwardKinematics(const VecX& q, const JointOverrides& overrides, std::vector<Pose>* X_BK) const;
  /// Convenience: allocates the result.
  std::vector<Pose> ForwardKinematics(const VecX& q) const;
  std::vector<Pose> ForwardKinematics(const VecX& q, const JointOverrides& overrides) const;

  /// Splits per-joint values by name (e.g. a stored grasp's `joints`) into q and overrides:
  /// actuated joints set their q entry (others keep *q's values), mimic joints whose value differs
  /// from multiplier * q[master] + offset by more than `tol` become overrides. Names of fixed or
  /// unknown joints are returned in *unknown (if given) and otherwise ignored.
  template <typename Map>
  void SplitJointValues(const Map& by_name, VecX* q, JointOverrides* overrides,
                        std::vector<std::string>* unknown = nullptr, double tol = 1e-12) const;

  /// True if one link is the other's parent (through one joint of any type).
  bool AreAdjacent(int link_a, int link_b) const;
  /// Link indices on the tree path between two links, both included, in path order.
  std::vector<int> LinkPath(int from_link, int to_link) const;

 private:
  std::string name_;
  std::string urdf_path_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<std::string> q_names_;
  std::vector<int> q_joints_;
  VecX q_lower_, q_upper_;
  std::unordered_map<std::string, int> link_by_name_, joint_by_name_;

  friend class RobotModelBuilder;
};

template <typename Map>
void RobotModel::SplitJointValues(const Map& by_name, VecX* q, JointOverrides* overrides,
                                  std::vector<std::string>* unknown, double tol) const {
  overrides->clear();
  for (const auto& [name, value] : by_name) {
    const int j = FindJoint(name);
    if (j < 0 || !joints_[j].moves()) {
      if (unknown) unknown->push_back(name);
      continue;
    }
    if (!joints_[j].is_mimic) (*q)[joints_[j].q_index] = value;
  }
  for (const auto& [name, value] : by_name) {
    const int j = FindJoint(name);
    if (j < 0 || !joints_[j].moves() || !joints_[j].is_mimic) continue;
    if (std::abs(JointValue(j, *q) - value) > tol) overrides->push_back({j, value});
  }
}

}  // namespace bigrasp
