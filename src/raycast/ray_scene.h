// First-hit ray queries against one triangle mesh (Embree 3, hidden behind a pimpl).
// Build once per mesh; the scene is immutable afterwards and Intersect / Occluded may be called
// concurrently from any number of threads (each call uses its own Embree context and ray).
// Precision: Embree intersects in float32; hit distances are accurate to ~1e-6 relative to the
// mesh's extent. Triangles are double-sided (a ray hits a triangle from either side).
#pragma once

#include <memory>
#include <optional>

#include "geometry/mesh.h"

namespace bigrasp {

struct RayHit {
  double t = 0.0;   // distance along the unit direction, metres
  Vec3 point;       // origin + t * dir, mesh frame M
  Vec3 normal;      // unit geometric normal of the hit triangle, by its winding (outward for an oriented mesh)
  int triangle = -1;  // index into TriangleMesh::triangles
};

class RayScene {
 public:
  /// Builds the BVH over mesh (vertices copied to float). Throws bigrasp::Error for an empty mesh.
  explicit RayScene(const TriangleMesh& mesh);
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;

  /// Nearest hit of the ray origin_M + t dir_M, t in [tmin, tmax]; dir need not be unit (it is
  /// normalised; t is in metres). nullopt when nothing is hit. Thread-safe.
  std::optional<RayHit> Intersect(const Vec3& origin, const Vec3& dir, double tmax = 1e30, double tmin = 0.0) const;
  /// True when anything lies on the ray in [tmin, tmax] (cheaper than Intersect). Thread-safe.
  bool Occluded(const Vec3& origin, const Vec3& dir, double tmax = 1e30, double tmin = 0.0) const;
  /// Number of triangles crossed by the ray in [tmin, tmax] (repeated first-hit queries; a hit
  /// exactly on a shared edge may be counted on both triangles). Thread-safe.
  int CountCrossings(const Vec3& origin, const Vec3& dir, double tmax = 1e30) const;

  const TriangleMesh& mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp
