#include "geometry/convex_hull.h"

#include <array>
#include <map>
#include <utility>

#include "core/error.h"
#include "geometry/qhull_run.h"

namespace bigrasp {

TriangleMesh ConvexHullMesh(const std::vector<Vec3>& points, const std::string& what) {
  if (points.size() < 4) Fail(what, ": ", points.size(), " points span no volume");
  std::vector<coordT> coords(points.size() * 3);
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + k] = points[i][k];
  detail::QhullRun run;
  char command[] = "qhull Qt";
  if (qh_new_qhull(&run.qh, 3, static_cast<int>(points.size()), coords.data(), False, command, nullptr,
                   run.messages) != 0) {
    Fail(what, ": no 3D convex hull (flat or degenerate points); qhull: ", run.Message());
  }
  qhT* qh = &run.qh;
  TriangleMesh m;
  m.source = what;
  std::map<int, int> index;
  facetT* facet;
  FORALLfacets {
    std::array<int, 3> tri{};
    int k = 0;
    vertexT *vertex, **vertexp;
    FOREACHvertex_(facet->vertices) {
      if (k == 3) break;
      const int id = qh_pointid(qh, vertex->point);
      auto it = index.find(id);
      if (it == index.end()) {
        it = index.emplace(id, static_cast<int>(m.vertices.size())).first;
        m.vertices.push_back(points[id]);
      }
      tri[k++] = it->second;
    }
    if (k < 3) continue;
    Eigen::Vector3i t(tri[0], tri[1], tri[2]);
    const Vec3 n(facet->normal[0], facet->normal[1], facet->normal[2]);
    const Vec3 c = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    if (c.dot(n) < 0) std::swap(t[1], t[2]);
    m.triangles.push_back(t);
  }
  return m;
}

}  // namespace bigrasp
