// Exact triangle-mesh intersection tests between hand link meshes and an object mesh: the slow,
// exact side of hand closing (the stepwise reference and the open-hand collision check), written
// here so that it does not depend on the FCL wrapper being ready (docs/hand_closing.md).
//
// Rule: two triangles intersect when an edge of one crosses the other (closed segment vs closed
// triangle, Moller-Trumbore, no tolerance). Touching at a single point counts; exactly coplanar
// overlapping triangles do not (measure zero for real poses). Two meshes intersect when any pair
// of triangles does; a mesh lying completely inside the other without surface crossings does NOT
// count here (see HandCollidesOpen in hand_closing.h for the containment test).
#pragma once

#include <memory>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp {

/// An object mesh with a bounding volume hierarchy over its triangles (axis-aligned boxes, median
/// split, <= 4 triangles per leaf). Immutable after construction; queries are thread-safe.
class MeshCollider {
 public:
  /// Builds the BVH. The mesh is copied. Throws Error for a mesh without triangles.
  explicit MeshCollider(const TriangleMesh& mesh_O);
  ~MeshCollider();
  MeshCollider(MeshCollider&&) noexcept;
  MeshCollider& operator=(MeshCollider&&) noexcept;

  const TriangleMesh& mesh() const;
  /// Bounding box of the object (frame O).
  const Eigen::AlignedBox3d& bounds() const;

  /// True when some triangle of `mesh_F` placed at X_OF (its frame F in O) intersects a triangle
  /// of the object. Allocation-free.
  bool Intersects(const TriangleMesh& mesh_F, const Pose& X_OF) const;

  /// All crossing points (in O) of intersecting triangle pairs: where an edge of one triangle
  /// passes through the other; object_triangle[i] is the object triangle of point i. Returns the
  /// number of points appended.
  int CrossingPoints(const TriangleMesh& mesh_F, const Pose& X_OF, std::vector<Vec3>* points_O,
                     std::vector<int>* object_triangle) const;

  /// First crossing of the closed segment a-b (frame O) with the object surface: true and
  /// *s in [0, 1] (the crossing is a + s (b - a)) and *triangle (object triangle index) of the
  /// smallest s; false when the segment crosses no triangle. Exact (SegmentCrossesTriangle over
  /// the BVH, no Embree); the slow side of the closing cross-check. Allocation-free.
  bool FirstSegmentHit(const Vec3& a, const Vec3& b, double* s, int* triangle) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Segment a-b vs triangle (p0, p1, p2), closed (endpoints and edges included). On a crossing
/// returns true and sets *s in [0, 1] (the crossing is a + s (b - a)). A segment parallel to the
/// triangle's plane never crosses.
bool SegmentCrossesTriangle(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1, const Vec3& p2,
                            double* s);

/// Triangle-triangle intersection by the edge-crossing rule above.
bool TrianglesIntersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                        const Vec3& b2);

}  // namespace bigrasp
