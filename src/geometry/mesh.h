// Triangle meshes. Vertices in metres, in the mesh's own frame (named by the owner, e.g. O for an
// object, or a link frame). Triangles are counter-clockwise seen from outside where the mesh is
// oriented; real scans may not be.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"

namespace bigrasp {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::string source;  // file it came from, or a generator's name; for messages

  size_t NumTriangles() const { return triangles.size(); }
  Vec3 Corner(size_t tri, int k) const { return vertices[triangles[tri][k]]; }
  /// Unnormalised face normal (cross product of the edges); zero for a degenerate triangle.
  Vec3 FaceNormalScaled(size_t tri) const {
    return (Corner(tri, 1) - Corner(tri, 0)).cross(Corner(tri, 2) - Corner(tri, 0));
  }
  Eigen::AlignedBox3d Bounds() const {
    Eigen::AlignedBox3d b;
    for (const auto& v : vertices) b.extend(v);
    return b;
  }
  /// Appends other's triangles, transformed by X_this_other.
  void Append(const TriangleMesh& other, const Pose& X_this_other = Pose::Identity()) {
    const int base = static_cast<int>(vertices.size());
    for (const auto& v : other.vertices) vertices.push_back(X_this_other * v);
    for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(base));
  }
};

}  // namespace bigrasp
