// Grasp wrench space and force-closure quality (paper section IV-C; docs/wrench_space.md).
//
// Model (textbook Ferrari-Canny, "union of cones" / L1 variant):
//  - Each contact i is a frictional point contact with Coulomb coefficient mu. Its friction cone has
//    half-angle alpha = atan(mu) about the INWARD normal -n_i and is approximated by k edges
//        f_ij = cos(alpha) * (-n_i) + sin(alpha) * (cos(theta_j) t1_i + sin(theta_j) t2_i),
//        theta_j = 2 pi j / k,  j = 0..k-1,
//    unit-length forces pushing INTO the object (t1_i, t2_i: the tangent basis of TangentBasis()).
//  - Each edge gives the 6D wrench w_ij = (f_ij, (p_i - c) x f_ij / rho), ordered (force, torque),
//    expressed in the object frame O; c is the centre of mass and rho > 0 a torque scale [m]
//    (e.g. the largest distance from c to the object surface) that makes the torque part unitless.
//  - The grasp wrench space is the convex hull of all w_ij of all contacts (both hands).
//  - Force closure iff the origin lies strictly inside the hull. The quality epsilon is the distance
//    from the origin to the nearest hull facet (the radius of the largest origin-centred ball in the
//    hull); 0 when not in force closure.
// Two exact methods (WrenchMethod): the default expanding polytope (grasp/wrench_epa.h, builds only
// the part of the hull near the origin, 100-400x faster) and the full hull of qhull's reentrant library
// (libqhull_r), kept as the reference. The volume always comes from qhull. Both are thread-safe
// when every thread uses its own WrenchSpaceWorkspace.
//
// Cost-conscious use (e.g. the planner): evaluate every candidate with compute_volume = false
// (force closure + epsilon only, expanding polytope), and call again with compute_volume = true
// only for the grasps that are kept. Epsilon and the force-closure verdict do not depend on
// compute_volume, so the second call agrees with the first.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "grasp/contact.h"

namespace bigrasp {

/// How force closure and epsilon are computed. Both are exact (up to a 1e-12 plane tolerance) and
/// give the same verdict and epsilon to 1e-9 on 1010 random contact sets (tests/grasp/wrench_epa_test.cc).
enum class WrenchMethod {
  /// Expanding polytope (Zheng 2013; grasp/wrench_epa.h): incremental hull grown only towards the
  /// facet nearest to the origin. On an internal numerical inconsistency it falls back to qhull
  /// (WrenchSpaceResult::qhull_fallback; counted in WrenchSpaceWorkspace::fallback_count()).
  kExpandingPolytope,
  /// Full convex hull with qhull; nearest facet by enumeration. Slow (thousands of facets).
  kQhull,
};

struct WrenchSpaceOptions {
  /// Coulomb friction coefficient (>= 0); the cone half-angle is atan(mu). mu = 0 gives one
  /// (normal) wrench per contact.
  double mu = 0.5;
  /// Number of edges of the polyhedral cone approximation (>= 3).
  int cone_edges = 8;
  /// Print qhull's messages (errors, precision warnings) to stderr. Off by default: they are kept in
  /// the workspace (WrenchSpaceWorkspace::last_qhull_message()).
  bool qhull_messages_to_stderr = false;
  /// Force-closure / epsilon method (see WrenchMethod).
  WrenchMethod method = WrenchMethod::kExpandingPolytope;
  /// kExpandingPolytope: most simplicial facets the polytope may create (memory bound, ~130 bytes
  /// each; realistic sets need < 3k). Reaching it falls back to qhull (WrenchSpaceResult::qhull_fallback).
  int max_polytope_facets = 1 << 20;
  /// Compute the hull volume (a full qhull hull with option FA, whatever `method` is; the volume is
  /// computed for every full-dimensional point set, in force closure or not). This is the expensive
  /// part: ~7-50 ms for 48-160 points. When false, volume = 0 and, with kExpandingPolytope, no full
  /// hull is built. The default stays true so that existing callers keep their volume; per-candidate
  /// callers should set it to false.
  bool compute_volume = true;
};

struct WrenchSpaceResult {
  bool force_closure = false;  ///< origin strictly inside the hull (epsilon > kForceClosureMargin)
  double epsilon = 0.0;        ///< distance origin -> nearest facet; 0 if not force closure
  double volume = 0.0;         ///< 6D volume of the hull (unitless); 0 if degenerate
  int num_wrenches = 0;        ///< number of 6D points (contacts x edges)
  /// kQhull: hull facets (after qhull's merging). kExpandingPolytope: simplicial facets created
  /// by the expanding polytope (including deleted ones). 0 if degenerate.
  int num_facets = 0;
  /// kExpandingPolytope only: points that became polytope vertices (the full hull uses all).
  int num_vertices = 0;
  /// kExpandingPolytope only: the expanding polytope hit a numerical inconsistency and the result
  /// (force closure, epsilon, num_facets) comes from qhull instead.
  bool qhull_fallback = false;
};

/// The origin must be farther than this from every facet to count as strictly inside (unitless,
/// wrench coordinates are O(1): unit forces, torques scaled by 1/rho). Well above qhull's rounding
/// error for O(100) points in 6D (~1e-14) and far below any useful grasp quality.
constexpr double kForceClosureMargin = 1e-9;

/// Per-thread scratch state (qhull's qhT, point buffer, message buffer). Reuse one per thread;
/// never share one between threads. Movable, not copyable.
class WrenchSpaceWorkspace {
 public:
  WrenchSpaceWorkspace();
  ~WrenchSpaceWorkspace();
  WrenchSpaceWorkspace(WrenchSpaceWorkspace&&) noexcept;
  WrenchSpaceWorkspace& operator=(WrenchSpaceWorkspace&&) noexcept;
  WrenchSpaceWorkspace(const WrenchSpaceWorkspace&) = delete;
  WrenchSpaceWorkspace& operator=(const WrenchSpaceWorkspace&) = delete;

  /// What qhull printed during the last hull computation (empty if nothing), e.g. the
  /// "initial simplex is flat" error of a degenerate input.
  const std::string& last_qhull_message() const;
  /// Evaluations with kExpandingPolytope through this workspace, and how many of them fell back to
  /// qhull (WrenchSpaceResult::qhull_fallback).
  long long expanding_polytope_count() const;
  long long fallback_count() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  friend WrenchSpaceResult EvaluateWrenchHull(const std::vector<Vec6>&, const WrenchSpaceOptions&,
                                              WrenchSpaceWorkspace*);
  friend WrenchSpaceResult EvaluateGraspWrenchSpace(const std::vector<Contact>&, const Vec3&, double,
                                                    const WrenchSpaceOptions&, WrenchSpaceWorkspace*);
};

/// Unit tangent basis (t1, t2) of unit normal n: (t1, t2, n) is right-handed and orthonormal.
/// t1 = normalize(a x n) where a is the coordinate axis least aligned with n (ties: x before y
/// before z). Deterministic; used to place the cone edges.
void TangentBasis(const Vec3& n, Vec3* t1, Vec3* t2);

/// Appends the cone-edge wrenches of `contacts` (see the model above) to *wrenches.
/// c_O: centre of mass in O [m]; rho > 0: torque scale [m]. Normals are normalised here.
/// Throws bigrasp::Error for rho <= 0, mu < 0, cone_edges < 3 or a zero / non-finite normal.
void BuildContactWrenches(const std::vector<Contact>& contacts, const Vec3& c_O, double rho,
                          const WrenchSpaceOptions& options, std::vector<Vec6>* wrenches);

/// Convex hull quality of arbitrary 6D points (force closure of their hull w.r.t. the origin,
/// epsilon, volume if options.compute_volume), with options.method. Degenerate inputs (fewer than
/// 7 points, points spanning less than 6 dimensions, qhull precision failures) are not force
/// closure: epsilon = volume = 0, no throw. workspace may be null (a thread_local workspace is used
/// then). With kExpandingPolytope and compute_volume = false, a warmed-up workspace does not
/// allocate.
WrenchSpaceResult EvaluateWrenchHull(const std::vector<Vec6>& wrenches,
                                     const WrenchSpaceOptions& options,
                                     WrenchSpaceWorkspace* workspace);

/// The grasp wrench space of `contacts` (the union of both hands' contacts): BuildContactWrenches
/// followed by EvaluateWrenchHull. No contacts -> not force closure. Thread-safe with one workspace
/// per thread (or workspace == nullptr).
WrenchSpaceResult EvaluateGraspWrenchSpace(const std::vector<Contact>& contacts, const Vec3& c_O,
                                           double rho, const WrenchSpaceOptions& options,
                                           WrenchSpaceWorkspace* workspace);

}  // namespace bigrasp
