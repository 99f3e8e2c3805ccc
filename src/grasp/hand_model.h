// HandModel: one robot hand, expressed relative to its grasp frame G, for closing the hand on an
// object (docs/hand_closing.md).
//
// Built once per (robot, side) from a RobotProfile; immutable afterwards and shared by threads.
//  - Finger joints (actuators): the profile's fingers, in profile order, each with its actuated
//    joints in profile order. A "finger joint" is one actuated URDF joint; its value is in rad
//    (revolute) or m (prismatic). All finger joints of the hand are numbered
//    0..num_finger_joints()-1 (finger by finger, joint by joint): the order of
//    ClosingResult::finger_joint_values. A finger joint's value is the actuator parameter of the
//    closing, which may run on after its own URDF joint stopped on a contact (adaptive coupling).
//  - Hand joints: every moving URDF joint on the way from the grasp link to a hand link, actuated
//    or <mimic>, in link tree order. Each is driven by one finger joint (its own, or the master of
//    a <mimic> joint): while it moves, value = clamp(multiplier * finger_value + offset, its URDF
//    limits). The hand joint values q_hand (size num_hand_joints()) are what LinkPoses takes and
//    what a closing stores: FK of them reproduces the contacts.
//  - FingerDrive (below): the one drive model of everything that moves fingers (fast closing, the
//    stepwise reference, the culling speed bound): actuator values -> hand joint values, per-joint
//    rates, and which joints a contact stops (the finger's coupling, robot_profile.h).
//  - Links: the profile's hand links plus the links between them and the grasp link. X_GK(q) is
//    the pose of link K in the grasp frame G; links whose path from G has no moving joint are
//    static (palm).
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
  std::string name;      ///< URDF joint name.
  int joint = -1;        ///< URDF joint index.
  int driver = -1;       ///< Finger joint index (0..num_finger_joints()-1).
  int finger = -1;       ///< The driver's finger (profile finger index).
  int link = -1;         ///< Hand link (index into HandModel::links()) this joint moves (its child).
  bool mimic = false;    ///< A <mimic> joint (not the actuated joint itself).
  bool prismatic = false;
  /// value = multiplier * driver value + offset while the joint moves (1, 0 for the actuated joint).
  double multiplier = 1.0, offset = 0.0;
  /// URDF limits of the joint's own value. `clamped`: the joint stops at them (true when its value
  /// at the open hand lies within them; a mimic joint whose limits its master's range already
  /// violates at the open hand, a URDF inconsistency, is not clamped).
  double lower = 0.0, upper = 0.0;
  bool clamped = false;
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
  /// Bit h set: hand joint h lies on the path from the palm to this link (its own joint included).
  uint64_t path_joints = 0;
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
  /// Motion bound (moving links): a change of the hand joint values moves no point p of this link
  /// farther (relative to G) than sum over entries e of (e.a * r + e.b) * |dv_{e.driver}| metres,
  /// summed over the entries whose hand joint e.hand_joint moves (FingerDrive: a stopped joint
  /// contributes nothing), where dv is the change of the finger joint (actuator) values and r bounds
  /// the distance of p from the K origin (bounding_radius for any point of the link; |centre_K| +
  /// radius for a sample group), for any start configuration. One entry per revolute hand joint on
  /// the path from the palm: a = |multiplier| (the joint's rate, FingerDrive::Rate), b =
  /// |multiplier| * (the lengths of the joint offsets between that joint and this link), because
  /// the distance of p from that joint's origin is at most r + b / a whatever the joint values;
  /// clamping at a limit only slows a joint. Empty with speed_bounded = false when a prismatic
  /// joint is on the path (never culled then).
  struct SpeedTerm {
    int hand_joint;
    int driver;
    double a, b;
  };
  std::vector<SpeedTerm> speed_bound;
  bool speed_bounded = false;
};

/// The state of a closing under the hand's drive (FingerDrive): actuator values, hand joint values
/// and what has stopped. Sized by FingerDrive::Start; copying it allocates, updating it does not.
struct DriveState {
  VecX v;                ///< finger joint (actuator) values, HandModel numbering (rad or m)
  VecX q;                ///< hand joint values (URDF joint values), HandModel::hand_joints() order
  uint64_t stopped = 0;  ///< bit h: hand joint h was stopped by a contact and keeps q[h]
  uint64_t active = 0;   ///< bit i: finger joint i still moves (not at closed, some joint of it moving)
};

class HandModel;

/// The one drive model of a hand: how actuator (finger joint) values move the URDF hand joints,
/// at which rates, and which joints a contact stops (the finger's FingerCoupling). The fast
/// closing, the stepwise reference and the culling speed bound all go through it. A view of a
/// HandModel (no state of its own; cheap to copy; thread-safe).
class FingerDrive {
 public:
  explicit FingerDrive(const HandModel& hand) : hand_(&hand) {}

  /// The open hand: v = open, nothing stopped, every finger joint whose open and closed values
  /// differ active, q = JointValues of v.
  void Start(DriveState* s) const;
  /// Hand joint values at actuator values v with s's stopped joints held at s.q:
  /// q[h] = s.q[h] if stopped, else clamp(multiplier * v[driver] + offset) (clamped joints only).
  /// *q may alias s.q. No allocation when *q has its size.
  void Evaluate(const DriveState& s, const VecX& v, VecX* q) const;
  /// Hand joints that move when the active finger joints move: not stopped, driver active.
  uint64_t MovingJoints(const DriveState& s) const;
  /// dq_h / dv_driver while joint h moves inside its limits (the mimic multiplier; 1 if actuated).
  double Rate(int h) const;
  /// Hand joints that a contact of hand link `link` stops (FingerCoupling of its finger):
  /// adaptive: the joints on the link's path from the palm (HandLink::path_joints);
  /// rigid: every hand joint driven by a finger joint that moves the link (mimic followers too).
  uint64_t StopJoints(int link) const;
  /// Stops StopJoints(link) at their current values s->q and updates s->active.
  void StopOnContact(DriveState* s, int link) const;
  /// Recomputes s->active: finger joint i is active iff v[i] != closed[i] and a hand joint it
  /// drives that moves a collision link (HandModel::touching_joints) is not stopped.
  void UpdateActive(DriveState* s) const;

 private:
  const HandModel* hand_;
};

class HandModel {
 public:
  /// Builds the hand model of `side`. Throws Error naming the profile if a hand link moves with a
  /// joint that is not a finger joint of that hand (e.g. an arm joint), if the grasp link itself
  /// moves relative to the hand, if a collision mesh cannot be loaded, or if the hand has more than
  /// 64 finger joints or 64 hand joints.
  static HandModel Build(const RobotProfile& profile, Side side, const HandModelOptions& options = {});

  Side side() const { return side_; }
  const std::string& robot_name() const { return robot_name_; }
  int num_fingers() const { return num_fingers_; }
  int num_finger_joints() const { return static_cast<int>(finger_joints_.size()); }
  const std::vector<HandFingerJoint>& finger_joints() const { return finger_joints_; }
  /// Finger joint indices of finger f (in profile order).
  const std::vector<int>& finger(int f) const { return fingers_.at(f); }
  /// Coupling of finger f (profile "coupling").
  FingerCoupling coupling(int f) const { return couplings_.at(f); }
  /// Name of finger f (profile).
  const std::string& finger_name(int f) const { return finger_names_.at(f); }
  const std::vector<HandJoint>& hand_joints() const { return hand_joints_; }
  int num_hand_joints() const { return static_cast<int>(hand_joints_.size()); }
  /// Bit h set: hand joint h is driven by finger joint i.
  uint64_t driven_joints(int i) const { return driven_.at(i); }
  /// Bit h set: hand joint h moves a link with a collision mesh (only those joints keep an
  /// actuator active; joints of geometry-free links, e.g. linkage bars, just follow).
  uint64_t touching_joints() const { return touching_joints_; }
  /// Links in tree order (a link's parent comes before it).
  const std::vector<HandLink>& links() const { return links_; }
  int num_links() const { return static_cast<int>(links_.size()); }
  /// Links with a collision mesh (indices into links()).
  const std::vector<int>& collision_links() const { return collision_links_; }
  /// The hand's drive model.
  FingerDrive drive() const { return FingerDrive(*this); }

  /// Open and closed finger joint values (size num_finger_joints()).
  const VecX& open() const { return open_; }
  const VecX& closed() const { return closed_; }
  /// Value of hand joint h for finger joint values v when nothing has stopped (clamped joints
  /// clamped to their limits).
  double HandJointValue(int h, const VecX& v) const;
  /// All hand joint values for finger joint values v, nothing stopped (size num_hand_joints()).
  VecX JointValues(const VecX& v) const;

  /// Pose of every hand link in G for hand joint values q_hand (size num_hand_joints()).
  /// *X_GK is resized to num_links() if needed (no allocation when it already has that size).
  void LinkPoses(const VecX& q_hand, std::vector<Pose>* X_GK) const;
  /// The same for finger joint values v (size num_finger_joints()), nothing stopped. Allocates.
  void LinkPosesAtFingers(const VecX& v, std::vector<Pose>* X_GK) const;

  /// Writes hand joint values q_hand into a robot configuration: the actuated joints' q entries
  /// (*q_robot), and for each mimic joint whose value differs from what q_robot gives it an entry
  /// in *overrides (existing entries of this hand's joints are replaced; others kept).
  void SetRobotJoints(const VecX& q_hand, VecX* q_robot, JointOverrides* overrides) const;
  /// The open hand in a robot configuration (no overrides needed: every joint follows its master).
  void SetRobotOpen(VecX* q_robot) const;

  /// The collision surfaces of all hand links at hand joint values q_hand, merged into one mesh
  /// in G (for pictures and tests).
  TriangleMesh MeshInG(const VecX& q_hand) const;

  /// Total number of surface samples on moving links.
  int num_samples() const;

 private:
  Side side_ = Side::kLeft;
  std::string robot_name_;
  int num_fingers_ = 0;
  std::vector<HandFingerJoint> finger_joints_;
  std::vector<std::vector<int>> fingers_;
  std::vector<FingerCoupling> couplings_;
  std::vector<std::string> finger_names_;
  std::vector<HandJoint> hand_joints_;
  std::vector<uint64_t> driven_;
  uint64_t touching_joints_ = 0;
  std::vector<HandLink> links_;
  std::vector<int> collision_links_;
  VecX open_, closed_;
};

/// Collision meshes of a link's URDF <collision> shapes merged into one mesh in the link frame K.
/// Throws Error if a mesh file cannot be loaded.
TriangleMesh LinkCollisionMesh(const Link& link, const HandModelOptions& options = {});

}  // namespace bigrasp
