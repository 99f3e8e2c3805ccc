// Generalized winding number (Jacobson et al. 2013) of a triangle soup, evaluated fast with a
// Barnes-Hut style tree (Barill et al. 2018, first order): the solid angle of a far BVH node is
// approximated by its area-weighted normal dipole; near nodes are summed exactly per triangle.
//
// w(p) = (1 / 4 pi) * sum of signed solid angles of the triangles seen from p. For a closed outward
// mesh it is 1 inside and 0 outside; where closed parts overlap it is 2, 3, ...; for an open surface
// (a vase with an open rim, a scan with holes) it varies smoothly and "w >= 0.5" is a robust inside
// test. The model (tree) is immutable after construction: Evaluate is safe to call from many threads.
#pragma once

#include <memory>
#include <vector>

#include "geometry/mesh.h"

namespace bigrasp {

class WindingNumber {
 public:
  /// Builds the tree over mesh (copied; the mesh may be discarded). beta: a node whose bounding
  /// sphere radius r satisfies |p - centre| > beta * r uses the dipole; larger is more exact.
  /// beta = 2 gives errors below ~1e-2 (tested), ample for a 0.5 threshold.
  explicit WindingNumber(const TriangleMesh& mesh, double beta = 2.0);
  ~WindingNumber();
  WindingNumber(WindingNumber&&) noexcept;
  WindingNumber& operator=(WindingNumber&&) noexcept;

  /// Approximate w(p_M), p in the mesh frame M.
  double Evaluate(const Vec3& p) const;
  /// Exact w(p_M) summed over all triangles (O(T); the reference for tests).
  double EvaluateExact(const Vec3& p) const;
  /// Evaluate(p) >= threshold.
  bool Inside(const Vec3& p, double threshold = 0.5) const { return Evaluate(p) >= threshold; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Signed solid angle (steradians) of triangle (a, b, c) seen from p (Van Oosterom & Strackee);
/// positive when the triangle is counter-clockwise seen from p. 0 when p lies in its plane.
double TriangleSolidAngle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p);

}  // namespace bigrasp
