#include "geometry/mesh_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

namespace bigrasp {
namespace {

int Find(std::vector<int>& parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

}  // namespace

std::vector<int> TrianglePartIds(const TriangleMesh& mesh, int* num_parts) {
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : mesh.triangles) {
    for (int k = 1; k < 3; ++k) {
      const int a = Find(parent, t[0]), b = Find(parent, t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<int> label(mesh.vertices.size(), -1), ids(mesh.triangles.size());
  int n = 0;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const int root = Find(parent, mesh.triangles[i][0]);
    if (label[root] < 0) label[root] = n++;
    ids[i] = label[root];
  }
  if (num_parts != nullptr) *num_parts = n;
  return ids;
}

MeshReport AnalyzeMesh(const TriangleMesh& mesh) {
  MeshReport r;
  r.num_vertices = mesh.vertices.size();
  r.num_triangles = mesh.triangles.size();
  r.bounds = mesh.Bounds();
  // Undirected edges (min, max, +1 if traversed min->max else -1).
  std::vector<std::tuple<int, int, int>> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b), a < b ? 1 : -1);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    int dir_sum = 0;
    while (j < edges.size() && std::get<0>(edges[j]) == std::get<0>(edges[i]) &&
           std::get<1>(edges[j]) == std::get<1>(edges[i])) {
      dir_sum += std::get<2>(edges[j]);
      ++j;
    }
    const size_t uses = j - i;
    if (uses == 1) {
      ++r.open_edges;
    } else if (uses > 2) {
      ++r.non_manifold_edges;
    } else if (dir_sum != 0) {
      ++r.inconsistent_edges;
    }
    i = j;
  }
  r.closed = r.open_edges == 0 && r.non_manifold_edges == 0 && r.inconsistent_edges == 0;
  const std::vector<int> part = TrianglePartIds(mesh, &r.parts);
  std::vector<double> part_volume(r.parts, 0.0);
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    r.area += 0.5 * mesh.FaceNormalScaled(i).norm();
    part_volume[part[i]] += mesh.Corner(i, 0).dot(mesh.Corner(i, 1).cross(mesh.Corner(i, 2))) / 6.0;
  }
  if (r.closed) {
    r.volume = 0.0;
    r.outward = true;
    for (double v : part_volume) {
      r.volume += std::abs(v);
      r.outward = r.outward && v > 0;
    }
  } else {
    r.volume = std::numeric_limits<double>::quiet_NaN();
  }
  return r;
}

}  // namespace bigrasp
