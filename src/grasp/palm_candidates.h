// Two-palm grasps: candidates for objects (or parts) too big for one hand, and the palm's contact
// model (docs/objects.md "Palm candidates", docs/wrench_space.md "Palm contacts").
//
// The paper's candidates come from medial spheres a hand can close around (radius <= the hand's
// max_grasp_radius). A box, crate, bin or large cylinder has no such part: it is lifted with two
// palms pressed on opposing faces. A palm candidate is a surface point P (outward normal n) where
//  - the surface is flat or gently curved over the palm: every surface normal within flat_radius of
//    P is within flat_angle of n, and the disc is filled (P is not at an edge);
//  - the opposing wall is a palm's width away: the ray from P into the object leaves it at Q after
//    min_width <= |PQ| <= max_width (thicker than one hand can wrap, within the arms' span), and
//    Q's outward normal lies within the friction cone (half-angle atan(mu)) of -n, so that two
//    palms pressing at P and Q can squeeze.
// Approach = -n (into the object), hand orientation = `directions` rolls about n of a fixed
// tangent. Algorithm 1 pairs palm candidates with each other and with medial ones.
//
// Placement (PlacePalm): the OPEN hand slides along the approach until it touches, and stops
// `gap` short of the surface. What touches is the hand's front: on most real hands (the bundled
// ARMAR-III's included) the open fingers reach 2-6 cm beyond the palm, so the hand presses with its
// finger pads and tips and, where the palm reaches, the palm. The contact is a patch: every hand
// point within patch_depth of the surface. It is modelled by up to four point contacts with
// Coulomb friction at the patch's extremes along its two principal axes (two for a line patch):
// the corners of the pressure distribution, which is what resists torsion about the normal. The
// fingers are NOT closed: closing curls them towards the palm and would pull the touching pads off
// the face (measured on ARMAR-III: the closed fingertips end 3 cm behind the open ones), so the
// press holds with the open hand as a rigid paddle. Docs: docs/wrench_space.md "Palm contacts".
#pragma once

#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"
#include "grasp/contact.h"
#include "medial/candidates.h"

namespace bigrasp {

class HandModel;
class RayScene;
class MeshCollider;

struct PalmCandidateOptions {
  bool enabled = true;
  double spacing = 0.03;        ///< m: one candidate point per cell of this edge
  double min_width = 0.0;       ///< m; 0 = twice the hands' max_grasp_radius (PrepareObject sets it)
  double max_width = 0.8;       ///< m: the two palms at most this far apart
  double flat_radius = 0.025;   ///< m: the disc the palm covers
  double flat_angle_deg = 25.0; ///< normals over the disc within this of n
  double mu = 0.5;              ///< friction for the opposing-wall cone (the run's mu)
  int directions = 4;           ///< hand rolls about n per point
  int max_candidates = 600;     ///< the most even subset (cell order) if there are more points
  /// Also accept points where the surface is curved across but straight along one direction over
  /// the disc's diameter (a bottle's or a vase's side): a flat palm presses them along a line
  /// (PlacePalm keeps only placements with a line patch of at least min_patch). Set by the planner
  /// for palm-only hands, which have no other way to grasp.
  bool line_contacts = false;
};

struct PalmCandidateStats {
  int points = 0;       ///< surface points tried
  int flat = 0;         ///< of which flat over the palm disc
  int opposed = 0;      ///< of which with an opposing wall in range and in the friction cone
  int candidates = 0;   ///< candidates emitted (points x directions)
};

/// Palm candidates of mesh_O (frame O, metres) with `scene` its ray scene. Deterministic.
std::vector<GraspCandidate> ComputePalmCandidates(const TriangleMesh& mesh_O, const RayScene& scene,
                                                  const PalmCandidateOptions& options,
                                                  PalmCandidateStats* stats = nullptr);

struct PalmPlacementOptions {
  /// m: the hand stops this short of the surface: more than the arms' IK error at the hand's
  /// front (0.1 mm + 1 mrad x 10 cm), so that the solved arms do not press the hand into the object.
  double gap = 2.5e-4;
  /// m: hand points within gap + this of the surface form the patch. gap + patch_depth + the IK
  /// error stays below the independent re-check's 1 mm contact-to-link tolerance (query/recheck.h).
  double patch_depth = 4.5e-4;
  double min_patch = 0.03;         ///< m: the patch's extent along its main axis at least this
  double point_spacing = 0.005;    ///< m: palm surface sampling
};

/// The open hand's surface points (G frame) that can touch first when the hand moves along +z of
/// G: the palm's (static collision links, sampled at point_spacing) and the fingers' (moving
/// links' samples) with a normal facing +z (a rigid body moving along z first touches with its
/// front), and every mesh vertex (corners have no single normal). Built once per hand.
struct PalmSurface {
  std::vector<Vec3> palm_G;
  std::vector<int> palm_link;    ///< HandModel link index of each palm point
  std::vector<Vec3> finger_G;    ///< moving links' points, open hand
  std::vector<int> finger_link;
  bool empty() const { return palm_G.empty(); }
  static PalmSurface Of(const HandModel& hand, double point_spacing);
};

struct PalmPlacement {
  bool ok = false;
  /// Why not ok: "no palm" (the hand has no static collision link), "hand misses" (no ray of the
  /// hand hits the object), "small patch", "hand penetrates".
  const char* why = "";
  Pose X_OG = Pose::Identity();   ///< hand frame with the palm `gap` from the surface
  std::vector<Contact> contacts;  ///< the patch's point contacts (hand = 0; link = robot link)
  std::vector<int> contact_hand_link;  ///< HandModel link of each contact
  double patch_extent[2] = {0, 0};     ///< m, along the patch's principal axes
};

/// Presses the open `hand` on palm candidate c (see the file comment); ok = false when the patch
/// is too small or a link would penetrate.
/// `collider` and `object` are the same object mesh (exact crossing test, and rays).
PalmPlacement PlacePalm(const HandModel& hand, const PalmSurface& palm, const RayScene& object,
                        const MeshCollider& collider, const GraspCandidate& c, double roll,
                        const PalmPlacementOptions& options = {});

}  // namespace bigrasp
