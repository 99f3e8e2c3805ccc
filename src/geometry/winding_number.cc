#include "geometry/winding_number.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bigrasp {

double TriangleSolidAngle(const Vec3& a0, const Vec3& b0, const Vec3& c0, const Vec3& p) {
  const Vec3 a = a0 - p, b = b0 - p, c = c0 - p;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(num, den);
}

struct WindingNumber::Impl {
  struct Node {
    Vec3 centre;        // area-weighted centroid of the node's triangles
    Vec3 area_normal;   // sum of (area * unit normal) = 0.5 * sum of scaled normals
    double radius = 0;  // bounding-sphere radius about centre
    int begin = 0, end = 0;  // triangle range in order
    int left = -1, right = -1;
  };
  std::vector<Vec3> a, b, c;  // triangle corners, in tree order
  std::vector<Node> nodes;
  double beta = 2.0;

  int Build(std::vector<int>& order, const std::vector<Vec3>& centroid, int begin, int end) {
    const int id = static_cast<int>(nodes.size());
    nodes.emplace_back();
    Eigen::AlignedBox3d box;
    for (int i = begin; i < end; ++i) box.extend(centroid[order[i]]);
    if (end - begin > 8) {
      int axis;
      box.sizes().maxCoeff(&axis);
      const int mid = (begin + end) / 2;
      std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                       [&](int x, int y) { return centroid[x][axis] < centroid[y][axis]; });
      const int l = Build(order, centroid, begin, mid);
      const int r = Build(order, centroid, mid, end);
      nodes[id].left = l;
      nodes[id].right = r;
    }
    nodes[id].begin = begin;
    nodes[id].end = end;
    return id;
  }

  double Query(const Vec3& p) const {
    double omega = 0.0;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes[stack[--top]];
      const Vec3 d = n.centre - p;
      const double dist = d.norm();
      if (dist > beta * n.radius) {
        omega += n.area_normal.dot(d) / (dist * dist * dist);
      } else if (n.left < 0) {
        for (int i = n.begin; i < n.end; ++i) omega += TriangleSolidAngle(a[i], b[i], c[i], p);
      } else {
        stack[top++] = n.left;
        stack[top++] = n.right;
      }
    }
    return omega / (4.0 * M_PI);
  }
};

WindingNumber::WindingNumber(const TriangleMesh& mesh, double beta) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.beta = beta;
  const int n = static_cast<int>(mesh.triangles.size());
  std::vector<Vec3> centroid(n);
  for (int i = 0; i < n; ++i) centroid[i] = (mesh.Corner(i, 0) + mesh.Corner(i, 1) + mesh.Corner(i, 2)) / 3.0;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return;
  m.Build(order, centroid, 0, n);
  m.a.resize(n);
  m.b.resize(n);
  m.c.resize(n);
  for (int i = 0; i < n; ++i) {
    m.a[i] = mesh.Corner(order[i], 0);
    m.b[i] = mesh.Corner(order[i], 1);
    m.c[i] = mesh.Corner(order[i], 2);
  }
  // Node moments, children before parents (children have larger ids).
  for (int id = static_cast<int>(m.nodes.size()) - 1; id >= 0; --id) {
    auto& node = m.nodes[id];
    double area = 0.0;
    Vec3 weighted = Vec3::Zero(), an = Vec3::Zero();
    for (int i = node.begin; i < node.end; ++i) {
      const Vec3 s = (m.b[i] - m.a[i]).cross(m.c[i] - m.a[i]);
      const double ai = 0.5 * s.norm();
      area += ai;
      weighted += ai * (m.a[i] + m.b[i] + m.c[i]) / 3.0;
      an += 0.5 * s;
    }
    node.centre = area > 0 ? Vec3(weighted / area) : Vec3(m.a[node.begin]);
    node.area_normal = an;
    double r2 = 0.0;
    for (int i = node.begin; i < node.end; ++i) {
      r2 = std::max({r2, (m.a[i] - node.centre).squaredNorm(), (m.b[i] - node.centre).squaredNorm(),
                     (m.c[i] - node.centre).squaredNorm()});
    }
    node.radius = std::sqrt(r2);
  }
}

WindingNumber::~WindingNumber() = default;
WindingNumber::WindingNumber(WindingNumber&&) noexcept = default;
WindingNumber& WindingNumber::operator=(WindingNumber&&) noexcept = default;

double WindingNumber::Evaluate(const Vec3& p) const {
  if (impl_->nodes.empty()) return 0.0;
  return impl_->Query(p);
}

double WindingNumber::EvaluateExact(const Vec3& p) const {
  double omega = 0.0;
  for (size_t i = 0; i < impl_->a.size(); ++i) omega += TriangleSolidAngle(impl_->a[i], impl_->b[i], impl_->c[i], p);
  return omega / (4.0 * M_PI);
}

}  // namespace bigrasp
