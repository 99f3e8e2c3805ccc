// Closing a hand on an object (paper IV-B: the hand is placed at a grasp frame in its open
// preshape and its fingers close until they touch the object; docs/hand_closing.md).
//
// Semantics (Simox's EndEffector::closeActors, the reference implementation of the paper,
// generalised to coupled hands through FingerDrive, hand_model.h):
//  - Fingers close independently of each other (finger-finger and finger-palm contacts are not
//    checked). All finger joints (actuators) of a finger step together at the same rate (rad or m)
//    from their open value toward their closed value; every hand joint they drive (mimic joints
//    included) moves at its rate (FingerDrive::Rate) and stops at its URDF limits.
//  - A contact of a link (moving it further would make it touch the object) STOPS for good the
//    joints FingerDrive::StopJoints names: with adaptive coupling (the default) the link's own
//    joint and the joints between it and the palm; the other branches and the distal joints keep
//    moving, so fingers wrap around the object and both jaws of a parallel gripper close until
//    each touches; with rigid coupling every joint driven by the actuators that move the link.
//    An actuator stops when it reaches its closed value or when none of its joints moves.
//  - Contacts: one per link that stopped a joint: the point on the object surface (frame O), the
//    object's unit surface normal there, oriented to face the touching link (against the link's
//    motion, i.e. outward for a closed mesh touched from outside), hand = 0 left / 1 right, link =
//    robot link index.
// Two implementations:
//  - CloseHandFast: surface sample points of each moving link sweep chords (one chord per closing
//    step of fast_step_rad / fast_step_m) cast as Embree rays against the object; the first hit
//    gives the joint values where that link meets the object.
//  - CloseHandReference: stepwise closing (step_rad / step_m) with an exact mesh-mesh intersection
//    test (MeshCollider) at each step; contact points by bisection of the stopping step.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/distance_bound.h"
#include "grasp/contact.h"
#include "grasp/hand_collision.h"
#include "grasp/hand_model.h"

namespace bigrasp {

class RayScene;

struct HandClosingOptions {
  /// Chord length in joint space of the fast path's sweeps (rad for revolute, m for prismatic
  /// finger joints). The chord of an arc of radius r and angle h deviates from it by
  /// r (1 - cos(h / 2)): 0.1 mm for r = 8 cm and h = 0.1 rad.
  double fast_step_rad = 0.1;
  double fast_step_m = 0.005;
  /// After a hit on a coarse chord the finger backs up 30 % of that chord and redoes the motion
  /// with chords of this size (for up to two coarse steps), so that the contact is found on a
  /// nearly exact chord. Set equal to the coarse step to disable.
  double fine_step_rad = 0.01;
  double fine_step_m = 0.001;
  /// A joint stopped by a hit ends this far (metres, along the hitting point's chord) before the
  /// exact hit, so that the touching link does not start its next sweep inside the object.
  double backoff = 1e-4;
  /// Contact refinement (m): the contact is the weighted mean of the ray hits of the patch the
  /// touching link would penetrate by about this depth (see RefineContact in hand_closing_fast.cc);
  /// 0 = the single first hit (off by up to the sample spacing).
  double contact_depth = 0.0003;
};

/// The object side of fast closing, built once per object and shared by threads (immutable):
/// the Embree scene of the mesh plus the object's "feature points" (points every
/// feature_spacing along its sharp edges, i.e. boundary edges and edges whose two faces' normals
/// differ by more than sharp_angle, endpoints included) in a uniform grid. The feature points are
/// swept backwards against the moving links, so that a convex object edge or corner that would
/// slip between the links' surface samples still stops the finger.
struct ClosingObjectOptions {
  double sharp_angle = 20.0 * M_PI / 180.0;  ///< rad
  double feature_spacing = 0.002;            ///< m
  /// Build a DistanceBoundGrid of the mesh: the fast path then skips every sample (and group of
  /// samples, and whole finger steps) that provably cannot reach the object in that step
  /// (docs/hand_closing.md, "culling"). Off = cast every leading sample (the unculled baseline).
  bool distance_bound = true;
  DistanceBoundOptions distance;
};
class ClosingObject {
 public:
  /// Builds the ray scene and the feature grid of mesh_O (frame O). Throws Error for an empty mesh.
  explicit ClosingObject(const TriangleMesh& mesh_O, const ClosingObjectOptions& options = {});
  ~ClosingObject();
  ClosingObject(ClosingObject&&) noexcept;
  ClosingObject& operator=(ClosingObject&&) noexcept;

  const RayScene& rays() const { return *rays_; }
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  const std::vector<Vec3>& feature_points() const { return features_; }
  /// Lower bound of the distance to the object surface (null when options.distance_bound = false,
  /// or when even 4x coarser cells than options.distance exceed its memory cap; then the closing
  /// runs without culling). A mesh that only fits with coarser cells gets them (see
  /// distance()->options()); distance_note() then holds the grid's refusal message.
  const DistanceBoundGrid* distance() const { return distance_.get(); }
  const std::string& distance_note() const { return distance_note_; }
  /// Calls fn(index) for every feature point in the cells overlapping box (a superset of the
  /// points inside box). Allocation-free.
  template <typename Fn>
  void ForFeaturesNear(const Eigen::AlignedBox3d& box, Fn&& fn) const;

 private:
  std::unique_ptr<RayScene> rays_;
  std::unique_ptr<DistanceBoundGrid> distance_;
  std::string distance_note_;
  Eigen::AlignedBox3d bounds_;
  std::vector<Vec3> features_;
  // Dense grid over bounds_ (cells of cell_ metres), CSR layout: points of cell c are
  // cell_points_[cell_start_[c] .. cell_start_[c + 1]).
  double cell_ = 1.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Ones();
  std::vector<int> cell_start_, cell_points_;
};

struct ClosingResult {
  /// Final value of every finger joint (actuator; HandModel numbering, rad or m). With adaptive
  /// coupling an actuator runs on after some of its joints stopped: the joints' own values are
  /// hand_joint_values.
  std::vector<double> finger_joint_values;
  /// Final value of every hand joint (URDF joint, mimic joints included; HandModel::hand_joints()
  /// order, rad or m): what a grasp stores. FK of them reproduces the contacts.
  std::vector<double> hand_joint_values;
  /// Contacts on the object, frame O (see the semantics above).
  std::vector<Contact> contacts;
  /// Hand link index (into HandModel::links()) of each contact.
  std::vector<int> contact_hand_link;
  /// Work done: rays cast (fast) or mesh-mesh checks (reference).
  int queries = 0;
};

/// Per-thread scratch space of CloseHandFast (link poses, joint buffers). Sized for one
/// HandModel at the first call; reuse it for every closing of that thread.
class HandClosingWorkspace {
 public:
  HandClosingWorkspace() = default;
  explicit HandClosingWorkspace(const HandModel& hand) { Reserve(hand); }
  void Reserve(const HandModel& hand);

  // Internal buffers (used by hand_closing_fast.cc).
  DriveState state;  ///< the closing's drive state (FingerDrive)
  VecX v1, q1;       ///< actuator and hand joint values at the end of the current step
  std::vector<Pose> X_GK0, X_GK1;
  std::vector<int> stop_links;  ///< links whose contact stops joints after this step
  /// Entry points (O) of the patch of a touching link, their normals and weights (canonical contact).
  struct PatchEntry {
    Vec3 p, n;
    double w;
  };
  std::vector<PatchEntry> patch;
  std::vector<int> lobe;
  struct FingerHit {
    double fraction;
    int link;
    double chord_length;
    Vec3 point_O, normal_O, dir_O;
  };
  std::vector<FingerHit> hits;  ///< one per finger
  std::vector<double> fine;     ///< per finger: fine chords left (0 = coarse)
  // Culling (with a distance bound): per link the speed bound ra * r + rb of the current step
  // pattern (m per unit step) and the distance bound of its sample sphere; per finger the step taken (rad, unit-step multiplier)
  // and whether that step is provably free of contact.
  std::vector<double> link_ra, link_rb, link_lb;
  // Distance bounds found earlier in this closing, per cluster and group (HandLink order): the
  // point (O) and its bound; valid when epoch matches the closing's (incremented per closing).
  struct BoundCache {
    Vec3 p = Vec3::Zero();
    double lb = 0.0;
    uint32_t epoch = 0;
  };
  std::vector<BoundCache> cluster_cache, group_cache;
  std::vector<int> cluster_offset, group_offset;
  uint32_t epoch = 0;
  std::vector<double> finger_step;
  std::vector<unsigned char> finger_free;
};

/// Closes `hand` placed at X_OG (grasp frame G in the object frame O) on `object` with swept
/// rays. Allocation-free once `workspace` and `*result` have their sizes (result vectors are
/// cleared and refilled). Thread-safe with one workspace and result per thread. A hand that
/// already intersects the object in its open preshape still closes (check HandCollidesOpen
/// first); joints blocked at the start keep their open values.
void CloseHandFast(const HandModel& hand, const RayScene& object, const Pose& X_OG,
                   HandClosingWorkspace* workspace, ClosingResult* result,
                   const HandClosingOptions& options = {});
/// The same with the object's feature points swept backwards against the links too (more
/// accurate on objects with sharp edges; docs/hand_closing.md). Same threading and allocation rules.
void CloseHandFast(const HandModel& hand, const ClosingObject& object, const Pose& X_OG,
                   HandClosingWorkspace* workspace, ClosingResult* result,
                   const HandClosingOptions& options = {});
ClosingResult CloseHandFast(const HandModel& hand, const ClosingObject& object, const Pose& X_OG,
                            HandClosingWorkspace* workspace, const HandClosingOptions& options = {});
/// Convenience overload returning the result (allocates).
ClosingResult CloseHandFast(const HandModel& hand, const RayScene& object, const Pose& X_OG,
                            HandClosingWorkspace* workspace, const HandClosingOptions& options = {});

/// Options of the slow reference closing.
struct ReferenceClosingOptions {
  /// Closing step, > 0: rad (revolute finger joints), m (prismatic).
  double step_rad = 0.01;
  double step_m = 0.001;
  /// Contact depth (m) of the canonical contact (see below); as HandClosingOptions::contact_depth.
  double contact_depth = 0.0003;
  /// Object feature points (frame O; ClosingObject::feature_points()) that take part in the
  /// canonical contact like the fast path's backward sweeps; null = link samples only (as the
  /// fast path with a plain RayScene).
  const std::vector<Vec3>* feature_points_O = nullptr;
  /// Legacy contact (contact_depth ignored): the mean crossing point of the link and object
  /// triangles at the first colliding fraction (depends on both tessellations; kept for comparison).
  bool crossing_mean_contact = false;
};

/// The slow reference: every step, all still-moving finger joints try value + step (clamped at
/// closed; hand joints follow through FingerDrive). For each finger, every collision link moved in
/// that step is tested against the object (MeshCollider::Intersects, exact triangle-triangle); the
/// finger's actuators then advance to the last free fraction of that step (10 bisections, i.e. to
/// step / 1024) of the intersecting link that collides first, the joints FingerDrive::StopJoints
/// names for that link stop there for good and the finger's other joints (other intersecting
/// links included) continue with the next step. A finger without intersection takes the new values.
///
/// Canonical contact of a stopping link (the same definition as the fast path's; docs/hand_closing.md):
/// from the last free configuration the finger's moving joints continue along the step direction
/// (joint parameter s). Every leading link surface sample (HandLink::samples_K whose outward normal
/// has a positive component along its motion) enters the object at some s_k, every object feature
/// point enters the link (through a face turned against its relative motion) at some s_k; s_first =
/// the smallest of these, ds = contact_depth / (speed of the first entering point). The contact is
/// the mean of the entry points with s_k <= s_first + ds, weighted by s_first + ds - s_k (the patch
/// the link would penetrate by contact_depth); its normal the same weighted mean of the object's
/// normals there (for a feature point: minus the link's), oriented against the link's motion. Here
/// the paths are followed in sub-chords of 1/8 step, each tested exactly against the object's
/// triangles (MeshCollider::FirstSegmentHit) or the link's triangles (brute force), searching up to
/// two steps past the first collision; if nothing enters there, the legacy crossing-mean contact is
/// used. Allocates; slow.
ClosingResult CloseHandReference(const HandModel& hand, const MeshCollider& object, const Pose& X_OG,
                                 const ReferenceClosingOptions& options);
/// The same with steps (step_rad, step_m), contact_depth and no feature points.
ClosingResult CloseHandReference(const HandModel& hand, const MeshCollider& object, const Pose& X_OG,
                                 double step_rad = 0.01, double step_m = 0.001, double contact_depth = 0.0003);

/// True when the hand in its open preshape at X_OG intersects the object (paper Algorithm 1,
/// line 1): any link surface crossing the object surface (MeshCollider), or, when `inside` is
/// given (a ray scene of the same, closed object mesh), a hand link lying completely inside the
/// object (crossing-count parity of one of its vertices). Thread-safe.
bool HandCollidesOpen(const HandModel& hand, const MeshCollider& object, const Pose& X_OG,
                      const RayScene* inside = nullptr);
/// Clearance of the open hand from the object (the planner's hand placement requires it: an open
/// hand that merely avoids touching may touch once the arms IK places it within its tolerance).
/// Built once per (hand, object); thread-safe.
class OpenHandClearance {
 public:
  /// object: its DistanceBoundGrid (if any) skips links provably far; exact distances otherwise
  /// (FCL, triangle to triangle). `hand` and `object` must outlive this object.
  OpenHandClearance(const HandModel& hand, const ClosingObject& object, const TriangleMesh& object_O);
  ~OpenHandClearance();
  OpenHandClearance(OpenHandClearance&&) noexcept;
  /// True when every collision link of the open hand at X_OG is at least `clearance` (m) from the
  /// object's surface.
  bool Clear(const Pose& X_OG, double clearance) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The same at arbitrary hand joint values.
/// q_hand: hand joint values (HandModel::hand_joints() order, e.g. ClosingResult::hand_joint_values).
bool HandCollidesAt(const HandModel& hand, const VecX& q_hand, const MeshCollider& object, const Pose& X_OG,
                    const RayScene* inside = nullptr);

}  // namespace bigrasp

namespace bigrasp {

template <typename Fn>
void ClosingObject::ForFeaturesNear(const Eigen::AlignedBox3d& box, Fn&& fn) const {
  if (features_.empty() || !bounds_.intersects(box)) return;
  const Eigen::Vector3i lo =
      ((box.min() - bounds_.min()) / cell_).array().floor().cast<int>().max(0).min(dims_.array() - 1);
  const Eigen::Vector3i hi =
      ((box.max() - bounds_.min()) / cell_).array().floor().cast<int>().max(0).min(dims_.array() - 1);
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      const int row = (z * dims_.y() + y) * dims_.x();
      for (int c = cell_start_[row + lo.x()], e = cell_start_[row + hi.x() + 1]; c < e; ++c) fn(cell_points_[c]);
    }
  }
}

}  // namespace bigrasp
