#include "geometry/primitives.h"

#include <cmath>
#include <map>
#include <utility>

#include "core/error.h"

namespace bigrasp {
namespace {

void FlipAll(TriangleMesh& m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
}

}  // namespace

double SignedVolume(const TriangleMesh& mesh) {
  double v6 = 0.0;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    v6 += mesh.Corner(i, 0).dot(mesh.Corner(i, 1).cross(mesh.Corner(i, 2)));
  }
  return v6 / 6.0;
}

TriangleMesh MakeBox(const Vec3& size) {
  if (!(size.minCoeff() > 0)) Fail("make box: size must be > 0, got ", size.transpose());
  TriangleMesh m;
  m.source = "box";
  const Vec3 h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  // Faces as quads (a, b, c, d) counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TriangleMesh MakeRevolution(const std::vector<Eigen::Vector2d>& profile_in, int segments) {
  if (profile_in.size() < 2) Fail("make revolution: profile needs >= 2 points, got ", profile_in.size());
  if (segments < 3) Fail("make revolution: segments must be >= 3, got ", segments);
  std::vector<Eigen::Vector2d> profile;
  if (profile_in.front().x() > 0) profile.emplace_back(0.0, profile_in.front().y());
  for (const auto& p : profile_in) {
    if (p.x() < 0 || !std::isfinite(p.x()) || !std::isfinite(p.y())) {
      Fail("make revolution: profile radius must be finite and >= 0, got (", p.x(), ", ", p.y(), ")");
    }
    profile.push_back(p);
  }
  if (profile_in.back().x() > 0) profile.emplace_back(0.0, profile_in.back().y());
  TriangleMesh m;
  m.source = "revolution";
  // ring[i]: index of the first vertex of profile point i; a pole has 1 vertex, a ring `segments`.
  std::vector<int> ring(profile.size());
  for (size_t i = 0; i < profile.size(); ++i) {
    ring[i] = static_cast<int>(m.vertices.size());
    if (profile[i].x() == 0.0) {
      m.vertices.emplace_back(0.0, 0.0, profile[i].y());
    } else {
      for (int s = 0; s < segments; ++s) {
        const double a = 2.0 * M_PI * s / segments;
        m.vertices.emplace_back(profile[i].x() * std::cos(a), profile[i].x() * std::sin(a), profile[i].y());
      }
    }
  }
  auto idx = [&](size_t i, int s) { return profile[i].x() == 0.0 ? ring[i] : ring[i] + (s % segments); };
  for (size_t i = 0; i + 1 < profile.size(); ++i) {
    const bool pole0 = profile[i].x() == 0.0, pole1 = profile[i + 1].x() == 0.0;
    if (pole0 && pole1) continue;  // segment along the axis: no surface
    for (int s = 0; s < segments; ++s) {
      const int a = idx(i, s), b = idx(i, s + 1), c = idx(i + 1, s + 1), d = idx(i + 1, s);
      if (pole0) {
        m.triangles.emplace_back(a, c, d);
      } else if (pole1) {
        m.triangles.emplace_back(a, b, c);
      } else {
        m.triangles.emplace_back(a, b, c);
        m.triangles.emplace_back(a, c, d);
      }
    }
  }
  if (SignedVolume(m) < 0) FlipAll(m);
  return m;
}

TriangleMesh MakeCylinder(double r, double len, int segments) {
  if (!(r > 0) || !(len > 0)) Fail("make cylinder: radius and length must be > 0, got ", r, ", ", len);
  TriangleMesh m = MakeRevolution({{r, -0.5 * len}, {r, 0.5 * len}}, segments);
  m.source = "cylinder";
  return m;
}

TriangleMesh MakeTube(const Vec3& a, const Vec3& b, double r, int segments) {
  const Vec3 d = b - a;
  if (!(d.norm() > 0)) Fail("make tube: end points must differ");
  TriangleMesh c = MakeCylinder(r, d.norm(), segments);
  Pose X;
  X.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), d.normalized()).toRotationMatrix();
  X.translation() = 0.5 * (a + b);
  TriangleMesh m;
  m.source = "tube";
  m.Append(c, X);
  return m;
}

TriangleMesh MakeCapsule(double r, double len, int segments, int rings) {
  if (!(r > 0) || !(len >= 0)) Fail("make capsule: radius must be > 0 and length >= 0, got ", r, ", ", len);
  if (rings < 1) Fail("make capsule: rings must be >= 1, got ", rings);
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i <= rings; ++i) {  // bottom hemisphere, from the pole up to the equator
    const double a = -0.5 * M_PI + 0.5 * M_PI * i / rings;
    profile.emplace_back(i == 0 ? 0.0 : r * std::cos(a), -0.5 * len + r * std::sin(a));
  }
  for (int i = (len > 0 ? 0 : 1); i <= rings; ++i) {  // top hemisphere
    const double a = 0.5 * M_PI * i / rings;
    profile.emplace_back(i == rings ? 0.0 : r * std::cos(a), 0.5 * len + r * std::sin(a));
  }
  TriangleMesh m = MakeRevolution(profile, segments);
  m.source = "capsule";
  return m;
}

TriangleMesh MakeTorus(double R, double r, int major_segments, int minor_segments) {
  if (!(r > 0) || !(R > r)) Fail("make torus: need 0 < r < R, got R=", R, " r=", r);
  if (major_segments < 3 || minor_segments < 3) Fail("make torus: segments must be >= 3");
  TriangleMesh m;
  m.source = "torus";
  for (int i = 0; i < major_segments; ++i) {
    const double u = 2.0 * M_PI * i / major_segments;
    for (int j = 0; j < minor_segments; ++j) {
      const double v = 2.0 * M_PI * j / minor_segments;
      const double rho = R + r * std::cos(v);
      m.vertices.emplace_back(rho * std::cos(u), rho * std::sin(u), r * std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return (i % major_segments) * minor_segments + (j % minor_segments); };
  for (int i = 0; i < major_segments; ++i) {
    for (int j = 0; j < minor_segments; ++j) {
      m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  if (SignedVolume(m) < 0) FlipAll(m);
  return m;
}

TriangleMesh MakeSphere(double r, int subdiv) {
  if (!(r > 0)) Fail("make sphere: radius must be > 0, got ", r);
  if (subdiv < 0 || subdiv > 7) Fail("make sphere: subdiv must be in [0, 7], got ", subdiv);
  TriangleMesh m;
  m.source = "sphere";
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  const double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& p : v) m.vertices.push_back(Vec3(p[0], p[1], p[2]).normalized());
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (const auto& t3 : f) m.triangles.emplace_back(t3[0], t3[1], t3[2]);
  for (int level = 0; level < subdiv; ++level) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const int id = static_cast<int>(m.vertices.size());
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      mid.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(m.triangles.size() * 4);
    for (const auto& tr : m.triangles) {
      const int a = midpoint(tr[0], tr[1]), b = midpoint(tr[1], tr[2]), c = midpoint(tr[2], tr[0]);
      next.emplace_back(tr[0], a, c);
      next.emplace_back(tr[1], b, a);
      next.emplace_back(tr[2], c, b);
      next.emplace_back(a, b, c);
    }
    m.triangles.swap(next);
  }
  for (auto& p : m.vertices) p *= r;
  if (SignedVolume(m) < 0) FlipAll(m);
  return m;
}

}  // namespace bigrasp
