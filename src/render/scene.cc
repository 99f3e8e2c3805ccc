#include "render/scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "core/error.h"

namespace bigrasp::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3f F(const Vec3& v) { return v.cast<float>(); }

void CheckOpacity(const char* op, double opacity) {
  if (!(opacity > 0.0 && opacity <= 1.0)) Fail(op, ": opacity ", opacity, "; expected in (0, 1]");
}

// Canonical index per distinct vertex position, so meshes with duplicated corners (STL) still get
// smooth normals.
std::vector<int> WeldIndex(const std::vector<Vec3>& vertices) {
  struct Hash {
    size_t operator()(const Vec3& v) const {
      size_t h = 1469598103934665603ull;
      for (int k = 0; k < 3; ++k) {
        uint64_t bits;
        const double x = v[k] == 0.0 ? 0.0 : v[k];  // -0 == +0
        std::memcpy(&bits, &x, sizeof(bits));
        h = (h ^ bits) * 1099511628211ull;
      }
      return h;
    }
  };
  struct Eq {
    bool operator()(const Vec3& a, const Vec3& b) const { return a == b; }
  };
  std::unordered_map<Vec3, int, Hash, Eq> first;
  first.reserve(vertices.size());
  std::vector<int> canon(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    canon[i] = first.emplace(vertices[i], static_cast<int>(i)).first->second;
  }
  return canon;
}

}  // namespace

void Scene::AddMesh(const TriangleMesh& mesh, const Pose& X_WM, const Vec3& rgb, double opacity,
                    double crease_angle) {
  AddMeshImpl(mesh, X_WM, rgb, nullptr, opacity, crease_angle);
}

void Scene::AddMeshColored(const TriangleMesh& mesh, const Pose& X_WM, const std::vector<Vec3>& vertex_rgb,
                           double opacity, double crease_angle) {
  if (vertex_rgb.size() != mesh.vertices.size()) {
    Fail("render: add coloured mesh '", mesh.source, "': ", vertex_rgb.size(), " colours for ",
         mesh.vertices.size(), " vertices; expected one per vertex");
  }
  AddMeshImpl(mesh, X_WM, Vec3(0.7, 0.7, 0.7), &vertex_rgb, opacity, crease_angle);
}

void Scene::AddMeshImpl(const TriangleMesh& mesh, const Pose& X_WM, const Vec3& rgb,
                        const std::vector<Vec3>* vertex_rgb, double opacity, double crease_angle) {
  CheckOpacity("render: add mesh", opacity);
  const int nv = static_cast<int>(mesh.vertices.size());
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= nv) {
        Fail("render: add mesh '", mesh.source, "': vertex index ", t[k], " out of range [0, ", nv, ")");
      }
    }
  }
  SceneMesh out;
  out.rgb = rgb;
  out.opacity = opacity;
  out.vertices_W.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) out.vertices_W.push_back(F(X_WM * v));
  out.triangles = mesh.triangles;
  if (vertex_rgb != nullptr) {
    for (const auto& c : *vertex_rgb) out.vertex_rgb.push_back(F(c));
  }
  // Face normals in M (area-scaled and unit), then crease-limited averages per corner.
  const size_t nt = mesh.triangles.size();
  std::vector<Vec3> face_scaled(nt), face_unit(nt);
  for (size_t t = 0; t < nt; ++t) {
    face_scaled[t] = mesh.FaceNormalScaled(t);
    const double n = face_scaled[t].norm();
    face_unit[t] = n > 0.0 ? Vec3(face_scaled[t] / n) : Vec3::Zero();
  }
  const std::vector<int> canon = WeldIndex(mesh.vertices);
  std::vector<int> start(nv + 1, 0), incident(3 * nt);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++start[canon[t[k]] + 1];
  }
  for (int i = 0; i < nv; ++i) start[i + 1] += start[i];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) incident[fill[canon[mesh.triangles[t][k]]]++] = static_cast<int>(t);
  }
  const double cos_crease = std::cos(std::max(crease_angle, 0.0));
  const Mat3 R_WM = X_WM.linear();
  out.corner_normals_W.resize(3 * nt);
  for (size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      Vec3 n = Vec3::Zero();
      if (crease_angle > 0.0) {
        const int v = canon[mesh.triangles[t][k]];
        for (int j = start[v]; j < start[v + 1]; ++j) {
          const int s = incident[j];
          if (face_unit[s].dot(face_unit[t]) >= cos_crease) n += face_scaled[s];
        }
      }
      if (!(n.norm() > 0.0)) n = face_unit[t];
      if (n.norm() > 0.0) n.normalize();
      out.corner_normals_W[3 * t + k] = F(R_WM * n);
    }
  }
  meshes_.push_back(std::move(out));
}

void Scene::AddSphere(const Vec3& p_W, double radius, const Vec3& rgb) {
  if (!(radius > 0.0)) Fail("render: add sphere: radius ", radius, "; expected > 0");
  spheres_.insert(spheres_.end(), {static_cast<float>(p_W.x()), static_cast<float>(p_W.y()),
                                   static_cast<float>(p_W.z()), static_cast<float>(radius)});
  sphere_rgb_.push_back(F(rgb));
}

void Scene::AddCylinder(const Vec3& a_W, const Vec3& b_W, double radius, const Vec3& rgb) {
  if (!(radius > 0.0)) Fail("render: add cylinder: radius ", radius, "; expected > 0");
  const float r = static_cast<float>(radius);
  cylinders_.insert(cylinders_.end(), {static_cast<float>(a_W.x()), static_cast<float>(a_W.y()),
                                       static_cast<float>(a_W.z()), r, static_cast<float>(b_W.x()),
                                       static_cast<float>(b_W.y()), static_cast<float>(b_W.z()), r});
  cylinder_rgb_.push_back(F(rgb));
}

void Scene::AddArrow(const Vec3& origin_W, const Vec3& dir_W, double length, double radius,
                     const Vec3& rgb) {
  if (!(dir_W.norm() > 0.0)) Fail("render: add arrow: zero direction");
  if (!(length > 0.0) || !(radius > 0.0)) {
    Fail("render: add arrow: length ", length, ", radius ", radius, "; expected > 0");
  }
  const Vec3 z = dir_W.normalized();
  const double head_len = std::min(0.3 * length, 8.0 * radius);
  const double head_r = 2.5 * radius;
  const Vec3 base = origin_W + (length - head_len) * z;
  AddCylinder(origin_W, base, radius, rgb);
  // Cone head as a small mesh with smooth side normals; all heads share one mesh (vertex colours).
  if (arrow_heads_ < 0) {
    arrow_heads_ = static_cast<int>(meshes_.size());
    meshes_.emplace_back();
  }
  SceneMesh& m = meshes_[arrow_heads_];
  const Vec3 x = z.unitOrthogonal();
  const Vec3 y = z.cross(x);
  constexpr int kSeg = 24;
  const int first = static_cast<int>(m.vertices_W.size());
  const Vec3 tip = origin_W + length * z;
  m.vertices_W.push_back(F(tip));
  m.vertices_W.push_back(F(base));
  for (int i = 0; i < kSeg; ++i) {
    const double a = 2.0 * kPi * i / kSeg;
    m.vertices_W.push_back(F(base + head_r * (std::cos(a) * x + std::sin(a) * y)));
  }
  for (int i = 0; i < kSeg + 2; ++i) m.vertex_rgb.push_back(F(rgb));
  auto side_normal = [&](double a) {
    const Vec3 radial = std::cos(a) * x + std::sin(a) * y;
    return F((head_len * radial + head_r * z).normalized());
  };
  for (int i = 0; i < kSeg; ++i) {
    const int j = (i + 1) % kSeg;
    const double a0 = 2.0 * kPi * i / kSeg, a1 = 2.0 * kPi * (i + 1) / kSeg;
    m.triangles.emplace_back(first, first + 2 + i, first + 2 + j);
    m.corner_normals_W.push_back(side_normal(0.5 * (a0 + a1)));
    m.corner_normals_W.push_back(side_normal(a0));
    m.corner_normals_W.push_back(side_normal(a1));
    m.triangles.emplace_back(first + 1, first + 2 + j, first + 2 + i);
    for (int k = 0; k < 3; ++k) m.corner_normals_W.push_back(F(-z));
  }
}

void Scene::AddEllipsoid(const Pose& X_WE, const Vec3& radii, const Vec3& rgb, double opacity) {
  CheckOpacity("render: add ellipsoid", opacity);
  if (!(radii.minCoeff() > 0.0)) Fail("render: add ellipsoid: radii ", radii.transpose(), "; expected > 0");
  constexpr int kLon = 64, kLat = 32;
  SceneMesh m;
  m.rgb = rgb;
  m.opacity = opacity;
  std::vector<Eigen::Vector3f> normals;
  const Mat3 R_WE = X_WE.linear();
  for (int i = 0; i <= kLat; ++i) {
    const double th = kPi * i / kLat;
    for (int j = 0; j < kLon; ++j) {
      const double ph = 2.0 * kPi * j / kLon;
      const Vec3 u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      const Vec3 p_E = radii.cwiseProduct(u);
      m.vertices_W.push_back(F(X_WE * p_E));
      normals.push_back(F(R_WE * u.cwiseQuotient(radii).normalized()));
    }
  }
  auto idx = [&](int i, int j) { return i * kLon + (j % kLon); };
  auto add = [&](int a, int b, int c) {
    m.triangles.emplace_back(a, b, c);
    m.corner_normals_W.push_back(normals[a]);
    m.corner_normals_W.push_back(normals[b]);
    m.corner_normals_W.push_back(normals[c]);
  };
  for (int i = 0; i < kLat; ++i) {
    for (int j = 0; j < kLon; ++j) {
      if (i > 0) add(idx(i, j), idx(i + 1, j), idx(i, j + 1));
      if (i + 1 < kLat) add(idx(i, j + 1), idx(i + 1, j), idx(i + 1, j + 1));
    }
  }
  meshes_.push_back(std::move(m));
}

void Scene::AddFrame(const Pose& X_WF, double length, double radius) {
  const Vec3 o = X_WF.translation();
  AddArrow(o, X_WF.linear().col(0), length, radius, Vec3(0.85, 0.15, 0.12));
  AddArrow(o, X_WF.linear().col(1), length, radius, Vec3(0.15, 0.7, 0.2));
  AddArrow(o, X_WF.linear().col(2), length, radius, Vec3(0.12, 0.3, 0.9));
}

Eigen::AlignedBox3d Scene::Bounds() const {
  Eigen::AlignedBox3d b;
  for (const auto& m : meshes_) {
    for (const auto& v : m.vertices_W) b.extend(v.cast<double>());
  }
  auto extend_ball = [&](const float* p) {
    const Vec3 c(p[0], p[1], p[2]);
    b.extend(c - Vec3::Constant(p[3]));
    b.extend(c + Vec3::Constant(p[3]));
  };
  for (size_t i = 0; i + 3 < spheres_.size(); i += 4) extend_ball(&spheres_[i]);
  for (size_t i = 0; i + 3 < cylinders_.size(); i += 4) extend_ball(&cylinders_[i]);
  return b;
}

bool Scene::Empty() const { return meshes_.empty() && spheres_.empty() && cylinders_.empty(); }

}  // namespace bigrasp::render
