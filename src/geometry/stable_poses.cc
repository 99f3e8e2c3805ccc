#include "geometry/stable_poses.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <unordered_map>

#include "core/error.h"

#include "geometry/qhull_run.h"

namespace bigrasp {

namespace {

// One face of the convex hull: a merged qhull facet.
struct HullFace {
  Vec3 n_O;                       // outward unit normal
  double offset = 0.0;            // plane: n_O . x + offset = 0
  std::vector<int> vertex_ids;    // polygon corners (indices into the hull input), CCW about n_O
  std::vector<Vec3> polygon_O;
  std::vector<int> neighbors;     // adjacent hull faces (qhull's facet neighbours)
  double area = 0.0;
  double height = 0.0;            // distance from M to the plane (> 0)
  Vec3 p_OP_O = Vec3::Zero();     // M's projection onto the plane
  double clearance = 0.0;         // min over edges of (distance inside the edge); < 0 outside
  bool stable = false;
  int next = -1;                  // the face it rolls onto (itself when stable)
};

using detail::QhullRun;

// Convex hull faces of `points` (merged facets) with their polygons ordered CCW about the normal.
std::vector<HullFace> HullFaces(const std::vector<Vec3>& points, double merge_distance, const std::string& what) {
  std::vector<coordT> coords(points.size() * 3);
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + k] = points[i][k];
  QhullRun run;
  // No 'Qt': facets stay merged, so a flat side is one polygon rather than several triangles.
  char command[64];
  if (merge_distance > 0.0) {
    std::snprintf(command, sizeof command, "qhull C-%.9g", merge_distance);
  } else {
    std::snprintf(command, sizeof command, "qhull");
  }
  const int exitcode = qh_new_qhull(&run.qh, 3, static_cast<int>(points.size()), coords.data(), False, command,
                                    nullptr, run.messages);
  if (exitcode != 0) {
    Fail(what, ": no 3D convex hull (flat or degenerate mesh?); qhull: ", run.Message());
  }
  qhT* qh = &run.qh;
  std::vector<HullFace> faces;
  facetT* facet;
  std::unordered_map<unsigned, int> index_of;  // qhull facet id -> face index
  FORALLfacets { index_of.emplace(facet->id, static_cast<int>(index_of.size())); }
  FORALLfacets {
    HullFace f;
    f.n_O = Vec3(facet->normal[0], facet->normal[1], facet->normal[2]);
    f.offset = facet->offset;
    vertexT *vertex, **vertexp;
    FOREACHvertex_(facet->vertices) { f.vertex_ids.push_back(qh_pointid(qh, vertex->point)); }
    facetT *neighbor, **neighborp;
    FOREACHneighbor_(facet) { f.neighbors.push_back(index_of.at(neighbor->id)); }
    faces.push_back(std::move(f));
  }
  // Polygon order: by angle about the normal around the corners' mean (inside a convex polygon).
  for (HullFace& f : faces) {
    const Vec3 n = f.n_O;
    const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 t1 = a.cross(n).normalized(), t2 = n.cross(t1);
    Vec3 mean = Vec3::Zero();
    for (int v : f.vertex_ids) mean += points[v];
    mean /= static_cast<double>(f.vertex_ids.size());
    std::vector<std::pair<double, int>> by_angle;
    for (int v : f.vertex_ids) {
      const Vec3 d = points[v] - mean;
      by_angle.emplace_back(std::atan2(d.dot(t2), d.dot(t1)), v);
    }
    std::sort(by_angle.begin(), by_angle.end());
    f.vertex_ids.clear();
    for (const auto& [angle, v] : by_angle) {
      f.vertex_ids.push_back(v);
      // Corners projected onto the plane: merged facets' corners lie within the merge distance of it.
      f.polygon_O.push_back(points[v] - (n.dot(points[v]) + f.offset) * n);
    }
    double area2 = 0.0;
    for (size_t i = 0; i < f.polygon_O.size(); ++i) {
      const Vec3& p = f.polygon_O[i];
      const Vec3& q = f.polygon_O[(i + 1) % f.polygon_O.size()];
      area2 += (p - mean).cross(q - mean).dot(n);
    }
    f.area = 0.5 * area2;
  }
  return faces;
}

// Distance from p to segment ab.
double SegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

std::vector<Vec3> FibonacciSphere(int n) {
  if (n < 1) Fail("Fibonacci sphere: n = ", n, "; expected >= 1");
  std::vector<Vec3> dirs(static_cast<size_t>(n));
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    dirs[static_cast<size_t>(i)] = Vec3(r * std::cos(phi), r * std::sin(phi), z);
  }
  return dirs;
}

std::vector<StablePose> ComputeStablePoses(const TriangleMesh& mesh_O, const Vec3& p_OM_O,
                                           const StablePoseOptions& options) {
  const std::string what = "stable poses of '" + mesh_O.source + "'";
  if (options.num_directions < 1)
    Fail(what, ": num_directions = ", options.num_directions, "; expected >= 1");
  if (!(options.edge_margin >= 0.0) || !std::isfinite(options.edge_margin))
    Fail(what, ": edge_margin = ", options.edge_margin, "; expected >= 0 (m)");
  if (!(options.merge_distance >= 0.0) || !std::isfinite(options.merge_distance))
    Fail(what, ": merge_distance = ", options.merge_distance, "; expected >= 0 (m)");
  if (!p_OM_O.allFinite()) Fail(what, ": centre of mass (", p_OM_O.transpose(), ") is not finite");

  // Hull input: the vertices used by triangles (unused ones would not touch a plane either, but a
  // stray vertex must not change the hull).
  std::vector<char> used(mesh_O.vertices.size(), 0);
  for (const auto& t : mesh_O.triangles)
    for (int k = 0; k < 3; ++k) used[static_cast<size_t>(t[k])] = 1;
  std::vector<Vec3> points;
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i]) points.push_back(mesh_O.vertices[i]);
  if (points.size() < 4) Fail(what, ": ", points.size(), " vertices; expected at least 4 for a 3D hull");
  std::vector<HullFace> faces = HullFaces(points, options.merge_distance, what);
  Eigen::AlignedBox3d bounds;
  for (const Vec3& p : points) bounds.extend(p);
  const double diag = bounds.sizes().norm();
  // M must be inside with room: a face through M would have zero height (no basin, no rolling).
  const double inside_tol = 1e-9 * diag;
  for (HullFace& f : faces) {
    f.height = -(f.n_O.dot(p_OM_O) + f.offset);
    if (!(f.height > inside_tol))
      Fail(what, ": the centre of mass (", p_OM_O.transpose(), ") is not strictly inside the convex hull (",
           f.height, " m inside the face with normal (", f.n_O.transpose(), "))");
    f.p_OP_O = p_OM_O + f.height * f.n_O;
  }

  // Stability and, for unstable faces, the tipping edge and the face across it.
  for (size_t i = 0; i < faces.size(); ++i) {
    HullFace& f = faces[i];
    const size_t m = f.polygon_O.size();
    double clearance = std::numeric_limits<double>::infinity();
    int tip_edge = -1;
    double best_dist = std::numeric_limits<double>::infinity(), best_out = -std::numeric_limits<double>::infinity();
    for (size_t e = 0; e < m; ++e) {
      const Vec3& a = f.polygon_O[e];
      const Vec3& b = f.polygon_O[(e + 1) % m];
      const Vec3 edge = b - a;
      if (!(edge.norm() > 0.0)) continue;
      const Vec3 out = edge.cross(f.n_O).normalized();  // in-plane, away from the polygon (CCW order)
      const double s = out.dot(f.p_OP_O - a);           // > 0: M's projection beyond this edge
      clearance = std::min(clearance, -s);
      // Tipping edge: the edge nearest to the projection; at a corner (equal distances) the one the
      // projection lies further beyond, which lowers M (the potential strictly decreases).
      const double d = SegmentDistance(f.p_OP_O, a, b);
      if (d < best_dist - 1e-12 * diag || (d <= best_dist + 1e-12 * diag && s > best_out)) {
        best_dist = std::min(best_dist, d);
        best_out = s;
        tip_edge = static_cast<int>(e);
      }
    }
    f.clearance = clearance;
    f.stable = clearance >= options.edge_margin && clearance > 0.0;
    if (f.stable || tip_edge < 0) {
      f.next = static_cast<int>(i);
      continue;
    }
    // The face across the tipping edge: the qhull neighbour whose corners include both edge corners
    // (on a convex polytope only the two faces sharing an edge hold both); failing that (a corner that
    // is a vertex of one facet only, e.g. on a merged facet), the neighbour whose plane passes nearest
    // to both corners.
    const size_t e0 = static_cast<size_t>(tip_edge), e1 = (e0 + 1) % m;
    const int va = f.vertex_ids[e0], vb = f.vertex_ids[e1];
    const Vec3& a = f.polygon_O[e0];
    const Vec3& b = f.polygon_O[e1];
    int across = -1;
    for (int j : f.neighbors) {
      const std::vector<int>& ids = faces[static_cast<size_t>(j)].vertex_ids;
      if (j != static_cast<int>(i) && std::find(ids.begin(), ids.end(), va) != ids.end() &&
          std::find(ids.begin(), ids.end(), vb) != ids.end()) {
        across = j;
        break;
      }
    }
    if (across < 0) {
      double across_off = std::numeric_limits<double>::infinity();
      for (int j : f.neighbors) {
        const HullFace& g = faces[static_cast<size_t>(j)];
        const double o = std::max(std::abs(g.n_O.dot(a) + g.offset), std::abs(g.n_O.dot(b) + g.offset));
        if (j != static_cast<int>(i) && o < across_off) across = j, across_off = o;
      }
    }
    BIGRASP_CHECK(across >= 0, what, ": no hull face across the tipping edge of face ", i);
    f.next = across;
  }

  // Where each face's basin ends. Tipping lowers M strictly unless the projection sits within the
  // margin of an edge; a cycle among such marginal faces ends on its lowest face, which then rests.
  std::vector<int> sink(faces.size(), -1);
  for (size_t i = 0; i < faces.size(); ++i) {
    std::vector<int> path;
    std::vector<char> on_path(faces.size(), 0);
    int k = static_cast<int>(i);
    while (sink[static_cast<size_t>(k)] < 0 && faces[static_cast<size_t>(k)].next != k && !on_path[static_cast<size_t>(k)]) {
      on_path[static_cast<size_t>(k)] = 1;
      path.push_back(k);
      k = faces[static_cast<size_t>(k)].next;
    }
    int end;
    if (sink[static_cast<size_t>(k)] >= 0) {
      end = sink[static_cast<size_t>(k)];
    } else if (faces[static_cast<size_t>(k)].next == k) {
      end = k;
    } else {  // cycle through k
      end = k;
      for (int c = faces[static_cast<size_t>(k)].next; c != k; c = faces[static_cast<size_t>(c)].next)
        if (faces[static_cast<size_t>(c)].height < faces[static_cast<size_t>(end)].height) end = c;
      faces[static_cast<size_t>(end)].next = end;
      faces[static_cast<size_t>(end)].stable = true;
    }
    for (int p : path) sink[static_cast<size_t>(p)] = end;
    sink[static_cast<size_t>(k)] = end;
  }

  // Basins: direction g leaves the hull through the face minimising t = height / (n . g) over
  // n . g > 0, i.e. maximising (n / height) . g (ties: the lower face index).
  std::vector<Vec3> w(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) w[i] = faces[i].n_O / faces[i].height;
  std::vector<long long> count(faces.size(), 0);
  for (const Vec3& g : FibonacciSphere(options.num_directions)) {
    size_t best = 0;
    double best_v = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < w.size(); ++i) {
      const double v = w[i].dot(g);
      if (v > best_v) best_v = v, best = i;
    }
    ++count[static_cast<size_t>(sink[best])];
  }
  std::vector<int> basin_faces(faces.size(), 0);
  for (size_t i = 0; i < faces.size(); ++i) ++basin_faces[static_cast<size_t>(sink[i])];

  std::vector<std::pair<long long, int>> order;
  for (size_t i = 0; i < faces.size(); ++i)
    if (faces[i].stable && faces[i].next == static_cast<int>(i)) order.emplace_back(count[i], static_cast<int>(i));
  std::sort(order.begin(), order.end(), [&](const auto& x, const auto& y) {
    if (x.first != y.first) return x.first > y.first;
    const HullFace& a = faces[static_cast<size_t>(x.second)];
    const HullFace& b = faces[static_cast<size_t>(y.second)];
    if (a.height != b.height) return a.height < b.height;
    for (int k = 0; k < 3; ++k)
      if (a.n_O[k] != b.n_O[k]) return a.n_O[k] < b.n_O[k];
    return x.second < y.second;
  });

  std::vector<StablePose> poses;
  for (const auto& [c, i] : order) {
    const HullFace& f = faces[static_cast<size_t>(i)];
    StablePose p;
    p.n_O = f.n_O;
    p.p_OP_O = f.p_OP_O;
    p.probability = static_cast<double>(c) / options.num_directions;
    p.com_height = f.height;
    p.area = f.area;
    p.polygon_O = f.polygon_O;
    p.basin_faces = basin_faces[static_cast<size_t>(i)];
    p.edge_clearance = f.clearance;
    // S in O: z up = -n, x = the object's x axis projected onto the plane (y when x is normal to it).
    const Vec3 z_O = -f.n_O;
    Vec3 x_O = Vec3::UnitX() - Vec3::UnitX().dot(z_O) * z_O;
    if (x_O.norm() < 1e-6) x_O = Vec3::UnitY() - Vec3::UnitY().dot(z_O) * z_O;
    x_O.normalize();
    Mat3 R_OS;
    R_OS.col(0) = x_O;
    R_OS.col(1) = z_O.cross(x_O);
    R_OS.col(2) = z_O;
    Pose X_OS = Pose::Identity();
    X_OS.linear() = R_OS;
    X_OS.translation() = f.p_OP_O;
    p.X_SO = X_OS.inverse();
    poses.push_back(std::move(p));
  }
  return poses;
}

std::vector<Pose> RestingObjectPoses(const StablePose& pose, const RestingPlacement& placement) {
  const RestingPlacement& r = placement;
  if (r.height_steps < 1 || r.yaw_steps < 1)
    Fail("resting object poses: height_steps = ", r.height_steps, ", yaw_steps = ", r.yaw_steps, "; expected >= 1");
  if (!std::isfinite(r.h_min) || !std::isfinite(r.h_max) || r.h_min > r.h_max)
    Fail("resting object poses: table heights [", r.h_min, ", ", r.h_max, "]; expected finite h_min <= h_max");
  std::vector<Pose> out;
  out.reserve(static_cast<size_t>(r.height_steps) * static_cast<size_t>(r.yaw_steps));
  for (int i = 0; i < r.height_steps; ++i) {
    const double h = r.height_steps == 1 ? 0.5 * (r.h_min + r.h_max)
                                         : r.h_min + (r.h_max - r.h_min) * i / (r.height_steps - 1);
    for (int k = 0; k < r.yaw_steps; ++k) {
      const double yaw = 2.0 * M_PI * k / r.yaw_steps;
      Pose X_TS = Pose::Identity();
      X_TS.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
      X_TS.translation() = Vec3(0, 0, h);
      out.push_back(r.X_BT * X_TS * pose.X_SO);
    }
  }
  return out;
}

}  // namespace bigrasp
