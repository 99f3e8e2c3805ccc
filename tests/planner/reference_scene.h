// A collision re-check of planned grasps for tests that shares no code with the planner's scene
// (collision/scene_collision.*, collision/robot_collision.*, collision/collision.*): every URDF
// collision shape of every link is an FCL primitive (box, cylinder, sphere) or an FCL OBBRSS mesh
// built here, posed by the caller (RobotModel's tree FK), and tested with fcl::collide /
// fcl::distance directly; a link fully inside the object is found by a winding number written here.
//
// Frames: O object, K link frames, S shape frames (Shape::X_KS). X_OKs: X_OK of every RobotModel
// link by link index (X_OK itself is a macro of <unistd.h>), from the caller. Metres. Touching
// counts as collision (FCL's rule).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"
#include "grasp/contact.h"
#include "kinematics/robot_profile.h"

namespace bigrasp::testing {

class ReferenceScene {
 public:
  /// object_O: a closed triangle mesh in O. Throws Error if a link's mesh cannot be loaded.
  ReferenceScene(const RobotProfile& profile, const TriangleMesh& object_O);
  ~ReferenceScene();

  /// The rule for the robot with OPEN hands (Algorithm 1 line 9, docs/planner.md): no link touches
  /// the object or lies inside it; no two links touch unless the profile ignores the pair; every
  /// link of hand h (0 left, 1 right) is at least min_clearance[h] from the object. One line per
  /// violation, naming the links.
  std::vector<std::string> OpenHandsProblems(const std::vector<Pose>& X_OKs,
                                             const std::array<double, 2>& min_clearance) const;

  /// The rule for the robot holding the object with CLOSED hands (lines 10-11, SceneCollision's
  /// kHeld as documented): no link outside the two hands touches the object or lies inside it; no
  /// two links touch unless the profile ignores the pair or both belong to the same hand (its
  /// fingers close independently); and the hands touch the object: each hand has a contact, every
  /// contact point is within contact_tol of its link's shapes (analytic point distance) and its link
  /// within contact_tol of the object (FCL distance).
  std::vector<std::string> ClosedHandsProblems(const std::vector<Pose>& X_OKs, const std::vector<Contact>& contacts,
                                               double contact_tol) const;

  /// Smallest distance of hand h's links to the object (0 when one touches it).
  double HandObjectDistance(int hand, const std::vector<Pose>& X_OKs) const;

  /// How far the surface of link k's exact shapes can lie outside the tessellation the planner's
  /// hand model measures the open-hand clearance on (n-gon cylinders, subdivided icospheres; boxes
  /// and meshes are exact): the largest gap between a shape and its inscribed tessellation.
  double TessellationGap(int k, int cylinder_segments, int sphere_subdivisions) const;
  /// A bound on the distance from p_K (a point in link k's frame) of any point of link k's shapes
  /// (each shape's bounding sphere about its frame origin).
  double ExtentAbout(int k, const Vec3& p_K) const;
  /// Centre of link k's first shape in K (throws if the link has none).
  Vec3 ShapeCentre(int k) const;
  bool HasShapes(int k) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp::testing
