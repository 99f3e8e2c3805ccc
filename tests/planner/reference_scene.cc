#include "planner/reference_scene.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/error.h"
#include "geometry/mesh_io.h"
#include "geometry/primitives.h"

namespace bigrasp::testing {
namespace {

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> MeshModel(const TriangleMesh& m) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> v(m.vertices.begin(), m.vertices.end());
  std::vector<fcl::Triangle> t;
  for (const auto& tri : m.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
  model->beginModel();
  model->addSubModel(v, t);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

// One URDF collision shape of a link.
struct RefShape {
  Shape shape;                 // the URDF description (type, sizes, X_KS)
  TriangleMesh mesh_S;         // kMesh: the scaled mesh in S
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  double radius = 0;           // bounding radius about S's origin
};

// Distance from a point p_S (in S) to a solid shape (0 inside).
double PointToTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Closest point on a triangle (Ericson, Real-Time Collision Detection, 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Generalised winding number of a closed mesh about p (1 inside, 0 outside): the triangles' solid
// angles (Van Oosterom and Strackee) over 4 pi.
double WindingNumber(const TriangleMesh& m, const Vec3& p) {
  double sum = 0;
  for (const auto& t : m.triangles) {
    const Vec3 a = m.vertices[t[0]] - p, b = m.vertices[t[1]] - p, c = m.vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4.0 * M_PI);
}

double PointToShape(const RefShape& s, const Vec3& p_S) {
  switch (s.shape.type) {
    case Shape::Type::kSphere:
      return std::max(0.0, p_S.norm() - s.shape.radius);
    case Shape::Type::kBox: {
      const Vec3 q = p_S.cwiseAbs() - 0.5 * s.shape.box_size;
      return q.cwiseMax(0.0).norm();
    }
    case Shape::Type::kCylinder: {
      const double dr = p_S.head<2>().norm() - s.shape.radius;
      const double dz = std::abs(p_S.z()) - 0.5 * s.shape.length;
      return Eigen::Vector2d(std::max(dr, 0.0), std::max(dz, 0.0)).norm();
    }
    case Shape::Type::kMesh: {
      if (WindingNumber(s.mesh_S, p_S) > 0.5) return 0.0;
      double d = INFINITY;
      for (const auto& t : s.mesh_S.triangles)
        d = std::min(d, PointToTriangle(p_S, s.mesh_S.vertices[t[0]], s.mesh_S.vertices[t[1]], s.mesh_S.vertices[t[2]]));
      return d;
    }
  }
  return INFINITY;
}

// Support function of the exact shape in direction n (unit, in S).
double Support(const Shape& s, const Vec3& n) {
  switch (s.type) {
    case Shape::Type::kSphere:
      return s.radius;
    case Shape::Type::kBox:
      return 0.5 * s.box_size.cwiseProduct(n.cwiseAbs()).sum();
    case Shape::Type::kCylinder:
      return s.radius * n.head<2>().norm() + 0.5 * s.length * std::abs(n.z());
    case Shape::Type::kMesh:
      return 0;
  }
  return 0;
}

template <typename... Args>
std::string Line(const Args&... args) {
  std::ostringstream os;
  os.precision(4);
  (os << ... << args);
  return os.str();
}

}  // namespace

struct ReferenceScene::Impl {
  const RobotProfile& profile;
  TriangleMesh object;
  std::shared_ptr<fcl::CollisionGeometryd> object_geometry;
  Vec3 object_centre;
  double object_radius = 0;
  std::vector<std::vector<RefShape>> shapes;  // per link
  std::vector<int> hand_of;                   // per link: 0 left, 1 right, -1 body

  Impl(const RobotProfile& p, const TriangleMesh& object_O) : profile(p), object(object_O) {
    object_geometry = MeshModel(object_O);
    const Eigen::AlignedBox3d b = object_O.Bounds();
    object_centre = b.center();
    object_radius = 0.5 * b.diagonal().norm();
    const RobotModel& model = p.model();
    shapes.resize(model.num_links());
    hand_of.assign(model.num_links(), -1);
    for (int h = 0; h < 2; ++h)
      for (int k : p.hand(h == 0 ? Side::kLeft : Side::kRight).link_indices) hand_of[k] = h;
    for (int k = 0; k < model.num_links(); ++k) {
      for (const Shape& s : model.link(k).collision) {
        RefShape r;
        r.shape = s;
        switch (s.type) {
          case Shape::Type::kBox:
            r.geometry = std::make_shared<fcl::Boxd>(s.box_size.x(), s.box_size.y(), s.box_size.z());
            r.radius = 0.5 * s.box_size.norm();
            break;
          case Shape::Type::kCylinder:
            r.geometry = std::make_shared<fcl::Cylinderd>(s.radius, s.length);
            r.radius = std::hypot(s.radius, 0.5 * s.length);
            break;
          case Shape::Type::kSphere:
            r.geometry = std::make_shared<fcl::Sphered>(s.radius);
            r.radius = s.radius;
            break;
          case Shape::Type::kMesh: {
            r.mesh_S = LoadMesh(s.mesh_path);
            for (Vec3& v : r.mesh_S.vertices) v = v.cwiseProduct(s.mesh_scale);
            if (r.mesh_S.NumTriangles() == 0) continue;
            r.geometry = MeshModel(r.mesh_S);
            for (const Vec3& v : r.mesh_S.vertices) r.radius = std::max(r.radius, v.norm());
            break;
          }
        }
        shapes[k].push_back(std::move(r));
      }
    }
  }

  const std::string& Name(int k) const { return profile.model().link(k).name; }

  static bool Collide(const RefShape& a, const Pose& X_OA, const std::shared_ptr<fcl::CollisionGeometryd>& gb,
                      const Pose& X_OB) {
    fcl::CollisionObjectd oa(a.geometry, X_OA), ob(gb, X_OB);
    fcl::CollisionRequestd req;
    req.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::CollisionResultd res;
    fcl::collide(&oa, &ob, req, res);
    return res.isCollision();
  }

  // Link k vs the object: touches (or lies inside) it.
  bool LinkHitsObject(int k, const Pose& X_OKs) const {
    for (const RefShape& s : shapes[k]) {
      const Pose X_OS = X_OKs * s.shape.X_KS;
      if ((X_OS.translation() - object_centre).norm() > s.radius + object_radius) continue;
      if (Collide(s, X_OS, object_geometry, Pose::Identity())) return true;
      // Not touching the surface: the solid shape is wholly inside or wholly outside; its centre says
      // which (a mesh shape: its first vertex).
      const Vec3 p_O = s.shape.type == Shape::Type::kMesh ? Vec3(X_OS * s.mesh_S.vertices[0]) : Vec3(X_OS.translation());
      if (WindingNumber(object, p_O) > 0.5) return true;
    }
    return false;
  }

  double LinkObjectDistance(int k, const Pose& X_OKs) const {
    double d = INFINITY;
    for (const RefShape& s : shapes[k]) {
      const Pose X_OS = X_OKs * s.shape.X_KS;
      if (Collide(s, X_OS, object_geometry, Pose::Identity())) return 0.0;
      fcl::CollisionObjectd oa(s.geometry, X_OS), ob(object_geometry, Pose::Identity());
      fcl::DistanceRequestd req;
      req.gjk_solver_type = fcl::GST_LIBCCD;
      fcl::DistanceResultd res;
      fcl::distance(&oa, &ob, req, res);
      d = std::min(d, res.min_distance);
    }
    return d;
  }

  bool LinksCollide(int a, int b, const std::vector<Pose>& X_OKs) const {
    for (const RefShape& sa : shapes[a]) {
      const Pose X_OA = X_OKs[a] * sa.shape.X_KS;
      for (const RefShape& sb : shapes[b]) {
        const Pose X_OB = X_OKs[b] * sb.shape.X_KS;
        if ((X_OA.translation() - X_OB.translation()).norm() > sa.radius + sb.radius) continue;
        if (Collide(sa, X_OA, sb.geometry, X_OB)) return true;
      }
    }
    return false;
  }

  // Self-collision: every pair of links with shapes the profile does not ignore; within_hands false
  // skips the pairs of two links of the same hand.
  void SelfProblems(const std::vector<Pose>& X_OKs, bool within_hands, std::vector<std::string>* out) const {
    const int n = static_cast<int>(shapes.size());
    for (int a = 0; a < n; ++a) {
      if (shapes[a].empty()) continue;
      for (int b = a + 1; b < n; ++b) {
        if (shapes[b].empty() || profile.IsIgnoredPair(a, b)) continue;
        if (!within_hands && hand_of[a] >= 0 && hand_of[a] == hand_of[b]) continue;
        if (LinksCollide(a, b, X_OKs)) out->push_back(Line("self-collision: ", Name(a), " / ", Name(b)));
      }
    }
  }

  void CheckPoses(const std::vector<Pose>& X_OKs) const {
    if (X_OKs.size() != shapes.size())
      Fail("reference scene: ", X_OKs.size(), " link poses for ", shapes.size(), " links");
  }
};

ReferenceScene::ReferenceScene(const RobotProfile& profile, const TriangleMesh& object_O)
    : impl_(std::make_unique<Impl>(profile, object_O)) {}
ReferenceScene::~ReferenceScene() = default;

std::vector<std::string> ReferenceScene::OpenHandsProblems(const std::vector<Pose>& X_OKs,
                                                           const std::array<double, 2>& min_clearance) const {
  const Impl& m = *impl_;
  m.CheckPoses(X_OKs);
  std::vector<std::string> out;
  for (size_t k = 0; k < X_OKs.size(); ++k) {
    if (m.shapes[k].empty()) continue;
    if (m.LinkHitsObject(static_cast<int>(k), X_OKs[k])) {
      out.push_back(Line("open hands: ", m.Name(static_cast<int>(k)), " / object"));
      continue;
    }
    const int h = m.hand_of[k];
    if (h < 0) continue;
    const double d = m.LinkObjectDistance(static_cast<int>(k), X_OKs[k]);
    if (d < min_clearance[h])
      out.push_back(Line("open hands: ", m.Name(static_cast<int>(k)), " is ", 1e3 * d, " mm from the object (< ",
                         1e3 * min_clearance[h], " mm)"));
  }
  m.SelfProblems(X_OKs, /*within_hands=*/true, &out);
  return out;
}

std::vector<std::string> ReferenceScene::ClosedHandsProblems(const std::vector<Pose>& X_OKs,
                                                             const std::vector<Contact>& contacts,
                                                             double contact_tol) const {
  const Impl& m = *impl_;
  m.CheckPoses(X_OKs);
  std::vector<std::string> out;
  for (size_t k = 0; k < X_OKs.size(); ++k)
    if (m.hand_of[k] < 0 && !m.shapes[k].empty() && m.LinkHitsObject(static_cast<int>(k), X_OKs[k]))
      out.push_back(Line("closed hands: body link ", m.Name(static_cast<int>(k)), " / object"));
  m.SelfProblems(X_OKs, /*within_hands=*/false, &out);
  int per_hand[2] = {0, 0};
  std::set<int> links;
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    if (c.hand != 0 && c.hand != 1) {
      out.push_back(Line("contact ", i, ": hand ", c.hand));
      continue;
    }
    ++per_hand[c.hand];
    if (c.link < 0 || c.link >= static_cast<int>(X_OKs.size()) || m.hand_of[c.link] != c.hand ||
        m.shapes[c.link].empty()) {
      out.push_back(Line("contact ", i, ": link ", c.link, " is not a link of hand ", c.hand, " with shapes"));
      continue;
    }
    double d = INFINITY;
    for (const RefShape& s : m.shapes[c.link])
      d = std::min(d, PointToShape(s, (X_OKs[c.link] * s.shape.X_KS).inverse() * c.p_O));
    if (d > contact_tol)
      out.push_back(Line("contact ", i, " (", m.Name(c.link), "): ", 1e3 * d, " mm from its link"));
    links.insert(c.link);
  }
  for (int h = 0; h < 2; ++h)
    if (per_hand[h] == 0) out.push_back(Line("closed hands: no contact of hand ", h));
  for (int k : links) {
    const double d = m.LinkObjectDistance(k, X_OKs[k]);
    if (d > contact_tol) out.push_back(Line("contact link ", m.Name(k), ": ", 1e3 * d, " mm from the object"));
  }
  return out;
}

double ReferenceScene::HandObjectDistance(int hand, const std::vector<Pose>& X_OKs) const {
  const Impl& m = *impl_;
  m.CheckPoses(X_OKs);
  double d = INFINITY;
  for (size_t k = 0; k < X_OKs.size(); ++k)
    if (m.hand_of[k] == hand && !m.shapes[k].empty())
      d = std::min(d, m.LinkObjectDistance(static_cast<int>(k), X_OKs[k]));
  return d;
}

double ReferenceScene::TessellationGap(int k, int cylinder_segments, int sphere_subdivisions) const {
  // For a convex shape C and an inscribed convex polytope P, the largest distance of a point of C
  // from P is max over unit n of h_C(n) - h_P(n); for these shapes it is attained at a face normal
  // of P, where h_P(n) is the face plane's offset.
  double gap = 0;
  for (const RefShape& s : impl_->shapes[k]) {
    TriangleMesh t;
    if (s.shape.type == Shape::Type::kCylinder) t = MakeCylinder(s.shape.radius, s.shape.length, cylinder_segments);
    else if (s.shape.type == Shape::Type::kSphere) t = MakeSphere(s.shape.radius, sphere_subdivisions);
    else continue;
    for (size_t i = 0; i < t.NumTriangles(); ++i) {
      const Vec3 n = t.FaceNormalScaled(i).normalized();
      gap = std::max(gap, Support(s.shape, n) - n.dot(t.Corner(i, 0)));
    }
  }
  return gap;
}

double ReferenceScene::ExtentAbout(int k, const Vec3& p_K) const {
  double r = 0;
  for (const RefShape& s : impl_->shapes[k]) r = std::max(r, (s.shape.X_KS.translation() - p_K).norm() + s.radius);
  return r;
}

Vec3 ReferenceScene::ShapeCentre(int k) const {
  if (impl_->shapes.at(k).empty()) Fail("reference scene: link ", k, " has no collision shape");
  return impl_->shapes[k].front().shape.X_KS.translation();
}

bool ReferenceScene::HasShapes(int k) const { return !impl_->shapes.at(k).empty(); }

}  // namespace bigrasp::testing
