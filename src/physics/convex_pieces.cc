#include "physics/convex_pieces.h"

#include <HACD/hacdHACD.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>

#include "collision/collision.h"
#include "core/error.h"
#include "core/rng.h"
#include "core/strings.h"
#include "geometry/convex_hull.h"
#include "geometry/winding_number.h"


namespace bigrasp {
namespace {


}  // namespace

std::vector<Vec3> FarthestPointSubset(const std::vector<Vec3>& points, int n) {
  if (static_cast<int>(points.size()) <= n) return points;
  size_t first = 0;
  for (size_t i = 1; i < points.size(); ++i) {
    const Vec3& a = points[i];
    const Vec3& b = points[first];
    if (std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z())) first = i;
  }
  std::vector<double> d(points.size(), std::numeric_limits<double>::infinity());
  std::vector<Vec3> out;
  size_t next = first;
  while (static_cast<int>(out.size()) < n) {
    const Vec3 added = points[next];
    out.push_back(added);
    double best = -1.0;
    for (size_t i = 0; i < points.size(); ++i) {
      d[i] = std::min(d[i], (points[i] - added).squaredNorm());
      if (d[i] > best) best = d[i], next = i;
    }
    if (best <= 0.0) break;
  }
  return out;
}

namespace {

void AppendU32(std::string* s, uint32_t v) {
  char b[4];
  for (int k = 0; k < 4; ++k) b[k] = static_cast<char>((v >> (8 * k)) & 0xFF);
  s->append(b, 4);
}
void AppendF64(std::string* s, double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  char b[8];
  for (int k = 0; k < 8; ++k) b[k] = static_cast<char>((u >> (8 * k)) & 0xFF);
  s->append(b, 8);
}

// Area-weighted surface samples of a mesh (about one per spacing^2), deterministic.
std::vector<Vec3> SurfaceSamples(const TriangleMesh& m, double spacing, uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> out;
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    const double area = 0.5 * m.FaceNormalScaled(t).norm();
    const double expected = area / (spacing * spacing);
    int n = static_cast<int>(expected);
    if (rng.Uniform() < expected - n) ++n;
    for (int i = 0; i < n; ++i) {
      double u = rng.Uniform(), v = rng.Uniform();
      if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
      out.push_back(m.Corner(t, 0) + u * (m.Corner(t, 1) - m.Corner(t, 0)) + v * (m.Corner(t, 2) - m.Corner(t, 0)));
    }
  }
  return out;
}

struct Stats {
  std::vector<double> d;
  void Summary(int total, double* mean, double* p95, double* max) const {
    std::vector<double> s = d;
    s.resize(std::max<size_t>(s.size(), static_cast<size_t>(total)), 0.0);
    std::sort(s.begin(), s.end());
    double sum = 0;
    for (double x : s) sum += x;
    *mean = s.empty() ? 0.0 : sum / static_cast<double>(s.size());
    *p95 = s.empty() ? 0.0 : s[static_cast<size_t>(0.95 * static_cast<double>(s.size() - 1))];
    *max = s.empty() ? 0.0 : s.back();
  }
};

}  // namespace

std::string ConvexPieceOptions::Key() const {
  return StrPrintf("hacd-remap cells=%.6g concavity=%.6g hacd_vertices=%d max_vertices=%d min_thickness=%.6g",
                   decimate_cells, concavity, hacd_vertices_per_hull, max_vertices_per_piece, min_thickness);
}

ConvexPieces ComputeConvexPieces(const TriangleMesh& mesh_O, const ConvexPieceOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (mesh_O.triangles.empty()) Fail(mesh_O.source, ": no triangles to decompose");
  // 1. Vertex-clustering decimation.
  const double cell = mesh_O.Bounds().diagonal().norm() / std::max(1.0, options.decimate_cells);
  std::map<std::array<int64_t, 3>, int> cell_of;
  std::vector<int> vid(mesh_O.vertices.size());
  std::vector<Vec3> sum;
  std::vector<int> count;
  for (size_t i = 0; i < mesh_O.vertices.size(); ++i) {
    const Vec3& v = mesh_O.vertices[i];
    const std::array<int64_t, 3> key{static_cast<int64_t>(std::floor(v.x() / cell)),
                                     static_cast<int64_t>(std::floor(v.y() / cell)),
                                     static_cast<int64_t>(std::floor(v.z() / cell))};
    auto it = cell_of.find(key);
    if (it == cell_of.end()) {
      it = cell_of.emplace(key, static_cast<int>(sum.size())).first;
      sum.push_back(Vec3::Zero());
      count.push_back(0);
    }
    vid[i] = it->second;
    sum[it->second] += v;
    ++count[it->second];
  }
  std::vector<HACD::Vec3<HACD::Real>> points;
  for (size_t i = 0; i < sum.size(); ++i) {
    const Vec3 c = sum[i] / count[i];
    points.emplace_back(c.x(), c.y(), c.z());
  }
  std::vector<HACD::Vec3<long>> triangles;
  std::set<std::array<int, 3>> seen;
  for (const auto& t : mesh_O.triangles) {
    const int a = vid[t[0]], b = vid[t[1]], c = vid[t[2]];
    if (a == b || b == c || a == c) continue;
    std::array<int, 3> k{a, b, c};
    std::sort(k.begin(), k.end());
    if (!seen.insert(k).second) continue;
    triangles.emplace_back(a, b, c);
  }
  // 2. HACD on the decimated mesh: the hull (planes) of each cluster.
  struct Plane {
    Vec3 n;
    double d;
  };
  std::vector<std::vector<Plane>> cluster_planes;
  if (triangles.size() >= 4) {
    HACD::HACD hacd;
    hacd.SetPoints(points.data());
    hacd.SetNPoints(points.size());
    hacd.SetTriangles(triangles.data());
    hacd.SetNTriangles(triangles.size());
    hacd.SetCompacityWeight(0.1);
    hacd.SetVolumeWeight(0.0);
    hacd.SetNClusters(1);
    hacd.SetNVerticesPerCH(static_cast<size_t>(options.hacd_vertices_per_hull));
    hacd.SetConcavity(options.concavity);
    hacd.SetAddExtraDistPoints(false);
    hacd.SetAddNeighboursDistPoints(false);
    hacd.SetAddFacesPoints(false);
    if (!hacd.Compute()) Fail(mesh_O.source, ": HACD convex decomposition failed");
    for (size_t c = 0; c < hacd.GetNClusters(); ++c) {
      std::vector<HACD::Vec3<HACD::Real>> hp(hacd.GetNPointsCH(c));
      std::vector<HACD::Vec3<long>> ht(hacd.GetNTrianglesCH(c));
      if (hp.size() < 4 || ht.empty() || !hacd.GetCH(c, hp.data(), ht.data())) continue;
      std::vector<Plane> planes;
      Vec3 centre = Vec3::Zero();
      for (const auto& p : hp) centre += Vec3(p.X(), p.Y(), p.Z());
      centre /= static_cast<double>(hp.size());
      for (const auto& t : ht) {
        const Vec3 a(hp[t.X()].X(), hp[t.X()].Y(), hp[t.X()].Z());
        const Vec3 b(hp[t.Y()].X(), hp[t.Y()].Y(), hp[t.Y()].Z());
        const Vec3 c3(hp[t.Z()].X(), hp[t.Z()].Y(), hp[t.Z()].Z());
        Vec3 n = (b - a).cross(c3 - a);
        if (n.norm() < 1e-15) continue;
        n.normalize();
        if (n.dot(centre - a) > 0) n = -n;  // outward
        planes.push_back({n, n.dot(a)});
      }
      if (std::getenv("BIGRASP_DEBUG_PIECES")) {
        Eigen::AlignedBox3d bb;
        for (const auto& p : hp) bb.extend(Vec3(p.X(), p.Y(), p.Z()));
        std::fprintf(stderr, "cluster %zu: %zu points, box %g %g %g .. %g %g %g\n", c, hp.size(), bb.min().x(), bb.min().y(), bb.min().z(), bb.max().x(), bb.max().y(), bb.max().z());
      }
      if (!planes.empty()) cluster_planes.push_back(std::move(planes));
    }
  }
  // 3. Original triangles -> the cluster hull whose boundary their centroid is deepest inside (or
  // least outside of): the largest plane distance is the smallest.
  const size_t n_pieces = std::max<size_t>(1, cluster_planes.size());
  std::vector<std::set<int>> piece_vertices(n_pieces);
  for (size_t t = 0; t < mesh_O.NumTriangles(); ++t) {
    const Vec3 c = (mesh_O.Corner(t, 0) + mesh_O.Corner(t, 1) + mesh_O.Corner(t, 2)) / 3.0;
    size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < cluster_planes.size(); ++k) {
      double d = -std::numeric_limits<double>::infinity();
      for (const Plane& p : cluster_planes[k]) d = std::max(d, p.n.dot(c) - p.d);
      if (d < best_d) best_d = d, best = k;
    }
    for (int k2 = 0; k2 < 3; ++k2) piece_vertices[best].insert(mesh_O.triangles[t][k2]);
  }
  ConvexPieces out;
  out.key = options.Key();
  for (size_t p = 0; p < piece_vertices.size(); ++p) {
    std::vector<Vec3> pts;
    for (int v : piece_vertices[p]) pts.push_back(mesh_O.vertices[v]);
    if (pts.size() < 4) continue;
    try {
      const TriangleMesh hull = ConvexHullMesh(pts, mesh_O.source);
      std::vector<Vec3> kept = FarthestPointSubset(hull.vertices, options.max_vertices_per_piece);
      // A piece thinner than min_thickness (its smallest principal extent) is dropped: MuJoCo's
      // qhull refuses near-flat hulls, and a sheet that thin has nothing to press on.
      Vec3 mean = Vec3::Zero();
      for (const Vec3& v : kept) mean += v;
      mean /= static_cast<double>(kept.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const Vec3& v : kept) cov += (v - mean) * (v - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      const Eigen::Matrix3d axes = es.eigenvectors();
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Vec3& v : kept) {
        const double t = (v - mean).dot(axes.col(0));
        lo = std::min(lo, t);
        hi = std::max(hi, t);
      }
      if (std::getenv("BIGRASP_DEBUG_PIECES"))
        std::fprintf(stderr, "piece %zu: %zu vertices, %zu hull vertices, thickness %g, eigen %g %g %g\n", p, pts.size(), hull.vertices.size(), hi - lo, es.eigenvalues()[0], es.eigenvalues()[1], es.eigenvalues()[2]);
      if (hi - lo < options.min_thickness) {
        ++out.dropped_thin;
        continue;
      }
      out.hulls_O.push_back(std::move(kept));
    } catch (const Error&) {
      continue;  // a flat piece (e.g. a sheet's patch) has no volume to collide with
    }
  }
  if (out.hulls_O.empty()) Fail(mesh_O.source, ": no convex piece with volume (flat mesh?)");
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::string EncodeConvexPieces(const ConvexPieces& pieces) {
  std::string s;
  AppendU32(&s, static_cast<uint32_t>(pieces.hulls_O.size()));
  for (const auto& h : pieces.hulls_O) {
    AppendU32(&s, static_cast<uint32_t>(h.size()));
    for (const Vec3& v : h)
      for (int k = 0; k < 3; ++k) AppendF64(&s, v[k]);
  }
  return s;
}

ConvexPieces DecodeConvexPieces(const std::string& blob, const std::string& key, const std::string& what) {
  size_t at = 0;
  auto u32 = [&]() -> uint32_t {
    if (at + 4 > blob.size()) Fail(what, ": convex pieces blob truncated at byte ", at);
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(static_cast<unsigned char>(blob[at + k])) << (8 * k);
    at += 4;
    return v;
  };
  auto f64 = [&]() -> double {
    if (at + 8 > blob.size()) Fail(what, ": convex pieces blob truncated at byte ", at);
    uint64_t u = 0;
    for (int k = 0; k < 8; ++k) u |= static_cast<uint64_t>(static_cast<unsigned char>(blob[at + k])) << (8 * k);
    at += 8;
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  };
  ConvexPieces p;
  p.key = key;
  const uint32_t n = u32();
  if (n == 0 || n > 100000) Fail(what, ": convex pieces blob has ", n, " pieces");
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t m = u32();
    if (m < 4 || m > 1000000) Fail(what, ": convex piece ", i, " has ", m, " vertices");
    std::vector<Vec3> h(m);
    for (uint32_t j = 0; j < m; ++j) {
      const double x = f64(), y = f64(), z = f64();
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) Fail(what, ": convex piece ", i, " has a non-finite vertex");
      h[j] = Vec3(x, y, z);
    }
    p.hulls_O.push_back(std::move(h));
  }
  if (at != blob.size()) Fail(what, ": convex pieces blob has ", blob.size() - at, " trailing bytes");
  return p;
}

PieceSurfaceError MeasurePieceSurfaceError(const TriangleMesh& mesh_O, const ConvexPieces& pieces, double spacing) {
  PieceSurfaceError e;
  e.pieces = static_cast<int>(pieces.hulls_O.size());
  const WindingNumber inside(mesh_O);
  const CollisionGeometry object = CollisionGeometry::FromMesh(mesh_O);
  const CollisionGeometry probe = CollisionGeometry::Sphere(1e-7);
  std::vector<TriangleMesh> hulls;
  std::vector<CollisionGeometry> hull_geoms;
  for (size_t i = 0; i < pieces.hulls_O.size(); ++i) {
    hulls.push_back(ConvexHullMesh(pieces.hulls_O[i], StrPrintf("piece %zu", i)));
    hull_geoms.push_back(CollisionGeometry::FromMesh(hulls.back()));
  }
  auto in_hull = [&](const TriangleMesh& h, const Vec3& p) {
    for (size_t t = 0; t < h.NumTriangles(); ++t) {
      const Vec3 n = h.FaceNormalScaled(t);
      if (n.dot(p - h.Corner(t, 0)) > 1e-9 * n.norm()) return false;
    }
    return true;
  };
  Stats beyond, missing;
  int beyond_total = 0;
  for (size_t i = 0; i < hulls.size(); ++i) {
    for (const Vec3& p : SurfaceSamples(hulls[i], spacing, 11 + i)) {
      ++beyond_total;
      bool covered = inside.Inside(p);
      for (size_t j = 0; !covered && j < hulls.size(); ++j) covered = j != i && in_hull(hulls[j], p);
      if (covered) continue;
      beyond.d.push_back(Distance(probe, Pose(Eigen::Translation3d(p)), object, Pose::Identity()));
    }
  }
  const std::vector<Vec3> on_mesh = SurfaceSamples(mesh_O, spacing, 7);
  for (const Vec3& p : on_mesh) {
    bool covered = false;
    for (const TriangleMesh& h : hulls) covered = covered || in_hull(h, p);
    if (covered) continue;
    double d = std::numeric_limits<double>::infinity();
    for (const CollisionGeometry& g : hull_geoms) d = std::min(d, Distance(probe, Pose(Eigen::Translation3d(p)), g, Pose::Identity()));
    missing.d.push_back(d);
  }
  beyond.Summary(beyond_total, &e.beyond_mean, &e.beyond_p95, &e.beyond_max);
  missing.Summary(static_cast<int>(on_mesh.size()), &e.missing_mean, &e.missing_p95, &e.missing_max);
  e.samples = beyond_total + static_cast<int>(on_mesh.size());
  return e;
}

}  // namespace bigrasp
