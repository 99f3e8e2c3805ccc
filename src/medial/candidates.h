// Single-hand grasp candidates from the grid of medial spheres (paper III-B).
//
// For each sphere with object angle >= min_object_angle_deg (120 deg in the paper) and radius <=
// max_radius (the hand can close around it), PCA of the centres of the accepted spheres within
// search_radius r_s gives eigenvalues lambda1 >= lambda2 >= lambda3 and eigenvectors e1, e2.
// rho = lambda2 / lambda1:
//  - rho <= rho_axis (0.01): local symmetry axis. Orientation P_o = e1; approach directions
//    perpendicular to e1 (axis_directions evenly spaced, 4 by default).
//  - rho_axis < rho <= rho_plane (0.4): rim of a local symmetry plane. P_o = e1; P_d = +-e2, the sign
//    making P_d point towards the neighbourhood's centre of gravity (into the object; the paper's
//    "beta >= 90 deg then -e2").
//  - rho > rho_plane: inside a symmetry plane: no candidate.
// The approach point P_g is the sphere's centre. With `flipped`, each candidate is also emitted with
// P_o = -e1 (the hand rolled by 180 deg about the approach).
//
// Choice of r_s: the paper does not give a value. The neighbourhood the PCA looks at should be the size
// of what the hand sees when it grasps, not a fraction of the object: a fixed fraction of a 2.8 m
// bicycle's size would average over whole frame junctions and wheels. The default (search_radius = 0)
// is therefore r_s = max(max_radius, 4 x sample spacing): hand-sized, and always several sample
// spacings wide so that the sampling noise of the sphere centres (a fraction of a spacing) does not
// turn an axis into a plane.
#pragma once

#include <vector>

#include "core/types.h"
#include "medial/medial_axis.h"

namespace bigrasp {

struct GraspCandidate {
  Vec3 p_OG;           // approach point P_g (a medial sphere centre; kPalm: the surface point), O frame, m
  Vec3 approach_O;     // approach vector P_d, unit, pointing INTO the object
  Vec3 orientation_O;  // hand orientation P_o = e1, unit, perpendicular to approach_O
  /// kAxis, kPlaneRim: the paper's medial candidates; kPalm: a palm pressed on a face too big for one
  /// hand (grasp/palm_candidates.h).
  enum Type { kAxis, kPlaneRim, kPalm } type = kAxis;
  int sphere = -1;     // index into MedialAxis::spheres
  double radius = 0;   // that sphere's radius, metres
};

struct CandidateOptions {
  double min_object_angle_deg = 120.0;
  double search_radius = 0.0;  // r_s in metres; 0 = auto (see above)
  double rho_axis = 0.01;
  double rho_plane = 0.4;
  /// Spheres with radius above this give no candidate (the hand's max_grasp_radius). Metres.
  double max_radius = 0.05;
  int axis_directions = 4;
  bool flipped = true;
  /// Thinning: at most one candidate sphere per cubic cell of this edge (metres), the one with the
  /// largest object angle. 0 = auto (r_s / 2); < 0 = keep every sphere.
  double spacing = 0.0;
  /// Spheres with fewer accepted neighbours (itself included) give no candidate (PCA undefined).
  int min_neighbors = 8;
  /// Thin-shell rims (ComputeShellRimCandidates): one candidate pair every shell_rim_spacing metres
  /// along each open rim, its grasp point shell_rim_depth metres in from the rim; spacing 0 = none.
  double shell_rim_spacing = 0.02;
  double shell_rim_depth = 0.01;
};

struct CandidateStats {
  double search_radius = 0;  // r_s used
  double spacing = 0;        // thinning cell used (0: none)
  int spheres = 0;           // all medial spheres
  int angle_ok = 0;          // object angle >= min
  int too_thick = 0;         // of those, radius > max_radius
  int few_neighbors = 0;     // thinned spheres with < min_neighbors neighbours
  int axis_spheres = 0, rim_spheres = 0, plane_spheres = 0;  // classification of the thinned spheres
  int axis_candidates = 0, rim_candidates = 0;
  int shell_rims = 0, shell_rim_candidates = 0;  // ComputeShellRimCandidates: open rims, their candidates
};

/// Grasp candidates of a medial axis; deterministic order (by sphere index, then direction).
/// Throws bigrasp::Error for invalid options (rho_axis > rho_plane, axis_directions < 1, ...).
std::vector<GraspCandidate> ComputeCandidates(const MedialAxis& axis, const CandidateOptions& opts,
                                              CandidateStats* stats = nullptr);

/// Candidates on the open rims of a thin shell (a glass, a bowl, a scan with a large hole left
/// open; MeshRepairReport::open_loops): where the mesh is a single sheet, the medial axis has no
/// sphere at the rim. Along each loop (vertex indices into mesh), every opts.shell_rim_spacing
/// metres (the first at half a spacing), a kPlaneRim candidate (sphere -1, radius 0) whose
/// approach lies in the sheet's tangent plane, perpendicular to the rim and pointing from beyond
/// the rim into the sheet, whose orientation is the rim's direction (and its reverse when
/// opts.flipped), so the fingers close across the sheet; its point is opts.shell_rim_depth in
/// from the rim. Counts in stats (added to, not reset). Deterministic order (loop, then arc length).
std::vector<GraspCandidate> ComputeShellRimCandidates(const TriangleMesh& mesh,
                                                      const std::vector<std::vector<int>>& loops,
                                                      const CandidateOptions& opts, CandidateStats* stats = nullptr);

/// The hand frame of a candidate: X_OG with z = approach_O (into the object), y = orientation_O,
/// x = y cross z, origin p_OG - standoff * approach_O (standoff in metres, >= 0 backs the hand out of
/// the object along the approach), then rolled by `roll` radians about its own z:
/// X_OG = X_OG0 * Rz(roll). See docs/notation.md.
Pose CandidateGraspFrame(const GraspCandidate& c, double standoff = 0.0, double roll = 0.0);

}  // namespace bigrasp
