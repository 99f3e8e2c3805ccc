// HandModel: one robot hand, expressed relative to its grasp frame G, for closing the hand on an
// object (docs/hand_closing.md).
//
// Built once per (robot, side) from a RobotProfile; immutable afterwards and shared by threads.
//  - Finger joints: the profile's fingers, in profile order, each with its actuated joints in
//    profile order. A "finger joint" is one actuated URDF joint; its value is in rad (revolute) or
//    m (prismatic). All finger joints of the hand are numbered 0..num_finger_joints()-1 (finger by
//    finger, joint by joint): this is the order of ClosingResult::finger_joint_values.
//  - Hand joints: every moving URDF joint on the way from the grasp link to a hand link. Each is
//    driven by one finger joint (its own, or the master of a <mimic> joint:
//    value = multiplier * finger_value + offset).
//  - Links: the profile's hand links plus the links between them and the grasp link. X_GK(v) is
//    the pose of link K in the grasp frame G for finger joint values v (size
//    num_finger_joints()); links whose path from G has no moving joint are static (palm).
//  - Each link with collision geometry has its collision surface as one triangle mesh in its link
//    frame K (URDF box / cylinder / sphere meshed with geometry/primitives.h, URDF meshes loaded
//    with their scale), and surface sample points with outward normals (for the ray sweeps).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/distance_bound.h"
#include "geometry/mesh.h"
#include "kinematics/robot_profile.h"

namespace bigrasp {

class RayScene;

struct HandModelOptions {
  /// Target spacing (m) of the surface sample points on moving links (area-weighted; the mesh
  /// vertices are always added too). Smaller = more rays per sweep, fewer missed contacts.
  double sample_spacing = 0.004;
  /// Cell sizes (m) of the sample groups and clusters (HandLink::sample_groups / sample_clusters)
  /// that the fast closing culls with the object's distance bound.
  double sample_group_cell = 0.006;
  double sample_cluster_cell = 0.02;
  /// Segments around URDF cylinders and subdivisions of URDF spheres when meshing them.
  int cylinder_segments = 16;
  int sphere_subdivisions = 2;
  /// Seed of the deterministic surface sampling.
  uint64_t seed = 1;
};

/// One finger joint (actuated URDF joint of a profile finger).
struct HandFingerJoint {
  std::string name;     ///< URDF joint name.
  int finger = -1;      ///< Index into the profile's fingers.
  int joint = -1;       ///< URDF joint index (RobotModel::joints()).
  int q_index = -1;     ///< Robot q index.
  bool prismatic = false;
  double open = 0.0;    ///< Open preshape value (rad or m).
  double closed = 0.0;  ///< Fully closed value (rad or m).
};

/// One moving URDF joint of the hand (actuated or mimic), driven by finger joint `driver`.
struct HandJoint {
  int joint = -1;        ///< URDF joint index.
  int driver = -1;       ///< Finger joint index (0..num_finger_joints()-1).
  double multiplier = 1.0, offset = 0.0;
};

/// One link of the hand model.
struct HandLink {
  std::string name;
  int link = -1;         ///< Robot link index.
  int parent = -1;       ///< Index into HandModel::links() of the parent; -1 for static links.
  int hand_joint = -1;   ///< Index into HandModel::hand_joints() of the joint from the parent (-1: fixed).
  Pose X_PJ = Pose::Identity();  ///< Joint frame in the parent link (URDF origin), if parent >= 0.
  Vec3 axis_J = Vec3::UnitX();
  bool prismatic = false;
  Pose X_GK_static = Pose::Identity();  ///< Pose in G for static links (parent == -1).
  /// Bit i set: finger joint i moves this link (relative to G). 0 for static links.
  uint64_t moved_by = 0;
  bool in_profile = false;  ///< Listed in the profile's hand links.
  // Collision surface in the link frame K (empty if the link has no collision geometry).
  TriangleMesh mesh_K;
  std::vector<Vec3> samples_K;          ///< Surface points, K frame.
  std::vector<Vec3> sample_normals_K;   ///< Unit outward normals of the samples (K frame).
  double bounding_radius = 0.0;         ///< Max distance of a mesh vertex from the K origin (m).
  /// Ray scene of mesh_K (moving links with a mesh only; else null). Immutable, thread-safe.
  std::shared_ptr<const RayScene> scene_K;
  /// Lower bound of the distance to mesh_K (moving links with a mesh only; else null): culls the
  /// object feature points that cannot reach the link in a closing step. Immutable, thread-safe.
  std::shared_ptr<const DistanceBoundGrid> distance_K;
  /// Culling hierarchy of the fast closing (moving links with samples; docs/hand_closing.md):
  /// samples_K is ordered by group, groups by cluster. A group holds the samples of one cell of
  /// HandModelOptions::sample_group_cell (K frame), a cluster the groups of one cell of
  /// sample_cluster_cell. Their spheres (centre_K, radius) hold their samples.
  /// Groups and clusters also split by the dominant axis of the sample normals (6 buckets), and
  /// keep a normal cone (unit axis normal_K, cos/sin of the half-angle) holding their normals, so
  /// that a group facing away from its motion is skipped as a whole.
  struct SampleGroup {
    Vec3 centre_K;
    double radius;
    Vec3 normal_K;
    double cone_cos, cone_sin;
    int begin, end;  ///< sample range
  };
  struct SampleCluster {
    Vec3 centre_K;
    double radius;  ///< holds the samples of its groups
    Vec3 normal_K;
    double cone_cos, cone_sin;
    int begin, end;  ///< group range
  };
  /// Spheres (K frame) that together hold the whole link mesh: the samples of one cell of
  /// sample_cluster_cell (all normals) and every mesh triangle assigned to the nearest of them by
  /// its centroid. For the closing's contact-free ("safe") steps.
  struct MeshSphere {
    Vec3 centre_K;
    double radius;
  };
  std::vector<SampleGroup> sample_groups;
  std::vector<SampleCluster> sample_clusters;
  std::vector<MeshSphere> mesh_spheres;
  /// A sphere (K frame) holding all samples and every mesh vertex, hence the whole mesh; radius 0
  /// without samples.
  Vec3 sample_centre_K = Vec3::Zero();
  double sample_radius = 0.0;
  /// Motion bound (moving links): a finger-joint change dv moves no point p of this link farther
  /// (relative to G) than sum over entries e of (e.a * r + e.b) * |dv_{e.driver}| metres, where r
  /// bounds the distance of p from the K origin (bounding_radius for any point of the link;
  /// |centre_K| + radius for a sample group), for any start configuration. Per revolute joint on
  /// the path from the palm driven by finger joint i: a = |multiplier|, b = |multiplier| * (the
  /// lengths of the joint offsets between that joint and this link), because the distance of p
  /// from that joint's origin is at most r + b / a whatever the joint values. Empty with
  /// speed_bounded = false when a prismatic joint is on the path (never culled then).
  struct SpeedTerm {
    int driver;
    double a, b;
  };
  std::vector<SpeedTerm> speed_bound;
  bool speed_bounded = false;
};

class HandModel {
 public:
  /// Builds the hand model of `side`. Throws Error naming the profile if a hand link moves with a
  /// joint that is not a finger joint of that hand (e.g. an arm joint), if the grasp link itself
  /// moves relative to the hand, if a collision mesh cannot be loaded, or if the hand has more than
  /// 64 finger joints.
  static HandModel Build(const RobotProfile& profile, Side side, const HandModelOptions& options = {});

  Side side() const { return side_; }
  const std::string& robot_name() const { return robot_name_; }
  int num_fingers() const { return num_fingers_; }
  int num_finger_joints() const { return static_cast<int>(finger_joints_.size()); }
  const std::vector<HandFingerJoint>& finger_joints() const { return finger_joints_; }
  /// Finger joint indices of finger f (in profile order).
  const std::vector<int>& finger(int f) const { return fingers_.at(f); }
  const std::vector<HandJoint>& hand_joints() const { return hand_joints_; }
  /// Links in tree order (a link's parent comes before it).
  const std::vector<HandLink>& links() const { return links_; }
  int num_links() const { return static_cast<int>(links_.size()); }
  /// Links with a collision mesh (indices into links()).
  const std::vector<int>& collision_links() const { return collision_links_; }

  /// Open and closed finger joint values (size num_finger_joints()).
  const VecX& open() const { return open_; }
  const VecX& closed() const { return closed_; }
  /// Value of URDF hand joint h for finger joint values v.
  double HandJointValue(int h, const VecX& v) const;

  /// Pose of every hand link in G for finger joint values v (size num_finger_joints()).
  /// *X_GK is resized to num_links() if needed (no allocation when it already has that size).
  void LinkPoses(const VecX& v, std::vector<Pose>* X_GK) const;

  /// Robot configuration q_robot with this hand's finger joints set to v (other entries unchanged).
  void SetRobotQ(const VecX& v, VecX* q_robot) const;

  /// The collision surfaces of all hand links at finger values v, merged into one mesh in G
  /// (for pictures and tests).
  TriangleMesh MeshInG(const VecX& v) const;

  /// Total number of surface samples on moving links.
  int num_samples() const;

 private:
  Side side_ = Side::kLeft;
  std::string robot_name_;
  int num_fingers_ = 0;
  std::vector<HandFingerJoint> finger_joints_;
  std::vector<std::vector<int>> fingers_;
  std::vector<HandJoint> hand_joints_;
  std::vector<HandLink> links_;
  std::vector<int> collision_links_;
  VecX open_, closed_;
};

/// Collision meshes of a link's URDF <collision> shapes merged into one mesh in the link frame K.
/// Throws Error if a mesh file cannot be loaded.
TriangleMesh LinkCollisionMesh(const Link& link, const HandModelOptions& options = {});

}  // namespace bigrasp
