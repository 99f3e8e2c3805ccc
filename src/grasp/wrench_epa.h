// Force closure and Ferrari-Canny epsilon of a 6D point set WITHOUT its full convex hull: the
// expanding polytope algorithm (EPA) of collision detection, as used for grasp quality by
// Y. Zheng, "An efficient algorithm for a grasp quality measure", IEEE T-RO 29(2), 2013.
// Algorithm and exactness argument: docs/wrench_space.md ("Fast method"). Used by
// EvaluateWrenchHull (grasp/wrench_space.h) with WrenchMethod::kExpandingPolytope; callable alone.
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.h"

namespace bigrasp {

/// Outcome of ComputeEpsilonExpandingPolytope.
enum class EpaStatus {
  kForceClosure,     ///< origin strictly inside conv(points); epsilon > margin
  kNotForceClosure,  ///< a unit direction u with max_i u.w_i <= margin was found
  kFlat,             ///< the points span fewer than 6 dimensions (no full-dimensional simplex)
  kFailed,           ///< internal inconsistency (rounding); the caller should use a full hull
};

struct EpaResult {
  EpaStatus status = EpaStatus::kFailed;
  /// kForceClosure: min over unit u of max_i u.w_i, i.e. the distance from the origin to the
  /// boundary of conv(points), exact up to the plane tolerance (see EpaWorkspace). 0 otherwise.
  double epsilon = 0.0;
  int iterations = 0;      ///< support-point queries (heap pops that reached a support search)
  int vertices = 0;        ///< points that became vertices of the expanding polytope (>= 7)
  int facets_created = 0;  ///< simplicial facets created in total (including deleted ones)
};

/// Reusable scratch memory of ComputeEpsilonExpandingPolytope (facet array, heap, hash table).
/// Capacity is kept across calls, so a warmed-up workspace does not allocate. One per thread;
/// never share one between threads. Copyable and movable (plain vectors).
class EpaWorkspace {
 public:
  struct Facet {
    int v[6];     ///< vertex indices (into the point array), v[5] is the apex it was built with
    int nb[6];    ///< nb[j]: the facet sharing all vertices except v[j]
    Vec6 normal;  ///< unit outward normal
    double offset;  ///< normal . x for x on the facet plane (signed distance of the plane from 0)
    bool alive;
  };
  struct HeapEntry {
    double offset;
    int facet;
  };
  struct HashEntry {
    uint64_t key;
    uint32_t stamp;
    int facet;
    int slot;
  };
  struct Horizon {
    int visible;  ///< facet that sees the new point
    int slot;     ///< its slot whose neighbour does not see it
  };

  std::vector<Facet> facets;
  std::vector<HeapEntry> heap;
  std::vector<HashEntry> hash;
  std::vector<int> stack, visible;
  std::vector<Horizon> horizon;
  std::vector<uint64_t> visit_stamp;  ///< per facet: 2*round (sees the point) or 2*round+1 (not)
  std::vector<uint8_t> is_vertex;     ///< per point
  uint64_t round = 0;
  uint32_t hash_round = 0;
  long long qr_planes = 0;  ///< statistics: new facets whose plane needed a QR (not the rotation)
};

/// Relative plane tolerance: a point counts as beyond a facet plane only if it is farther than
/// kEpaPlaneTolerance * max_i |w_i| (Euclidean norm). Rounding error of a facet plane through
/// O(1) points is ~1e-15; coplanar cone-edge points (all 8 edges of one contact lie in a 2D flat)
/// sit on facet planes to that precision, so they are not added. The reported epsilon is within
/// this tolerance of the exact value (docs/wrench_space.md).
constexpr double kEpaPlaneTolerance = 1e-12;

/// Force closure and epsilon of the convex hull of points[0..count) (6D, any order, typically
/// grasp wrenches). Force closure iff min over unit u of max_i u.w_i > margin (margin >= 0;
/// bigrasp uses kForceClosureMargin); epsilon is that minimum. Never throws; never allocates with
/// a warmed-up workspace. Cost: a few support searches over all points per polytope vertex added;
/// only the part of the hull near the origin is built. Precondition: finite coordinates (a NaN
/// gives kFailed), count < 65536. max_facets caps the facets created (memory bound, ~130 bytes
/// each); reaching it gives kFailed.
EpaResult ComputeEpsilonExpandingPolytope(const Vec6* points, int count, double margin, EpaWorkspace* ws,
                                          int max_facets = 1 << 20);

}  // namespace bigrasp
