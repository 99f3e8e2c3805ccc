// Topology and size of a triangle mesh: parts, open and non-manifold edges, closedness, volume.
#pragma once

#include "geometry/mesh.h"

namespace bigrasp {

struct MeshReport {
  size_t num_vertices = 0;
  size_t num_triangles = 0;
  int parts = 0;                 // connected components (triangles sharing an edge or a vertex)
  int open_edges = 0;            // edges used by exactly one triangle (boundary / holes)
  int non_manifold_edges = 0;    // edges used by three or more triangles
  int inconsistent_edges = 0;    // manifold edges whose two triangles traverse it the same way (flipped faces)
  bool closed = false;           // no open, non-manifold or inconsistent edges
  double area = 0.0;             // m^2
  /// m^3: sum over parts of |signed volume| when closed (overlapping parts are counted twice);
  /// NaN when the mesh is not closed (volume undefined).
  double volume = 0.0;
  bool outward = false;          // closed and every part has positive signed volume (normals outward)
  Eigen::AlignedBox3d bounds;    // metres, mesh frame
};

/// Analyses mesh (no preconditions beyond valid indices). O(T log T).
MeshReport AnalyzeMesh(const TriangleMesh& mesh);

/// Connected component (part) index of each triangle, parts numbered 0.. in order of first triangle.
std::vector<int> TrianglePartIds(const TriangleMesh& mesh, int* num_parts = nullptr);

}  // namespace bigrasp
