#include "grasp/hand_collision.h"

#include <algorithm>
#include <array>
#include <numeric>

#include "core/error.h"

namespace bigrasp {

bool SegmentCrossesTriangle(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1, const Vec3& p2,
                            double* s) {
  const Vec3 d = b - a;
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec3 h = d.cross(e2);
  const double det = e1.dot(h);
  if (det == 0.0) return false;
  const double inv = 1.0 / det;
  const Vec3 o = a - p0;
  const double u = o.dot(h) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 qv = o.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(qv) * inv;
  if (t < 0.0 || t > 1.0) return false;
  *s = t;
  return true;
}

bool TrianglesIntersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                        const Vec3& b2) {
  double s;
  return SegmentCrossesTriangle(a0, a1, b0, b1, b2, &s) || SegmentCrossesTriangle(a1, a2, b0, b1, b2, &s) ||
         SegmentCrossesTriangle(a2, a0, b0, b1, b2, &s) || SegmentCrossesTriangle(b0, b1, a0, a1, a2, &s) ||
         SegmentCrossesTriangle(b1, b2, a0, a1, a2, &s) || SegmentCrossesTriangle(b2, b0, a0, a1, a2, &s);
}

struct MeshCollider::Impl {
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children (internal node)
    int begin = 0, end = 0;     // triangle range in order (leaf when left < 0)
  };
  TriangleMesh mesh;
  std::vector<Node> nodes;
  std::vector<int> order;
  std::vector<Eigen::AlignedBox3d> tri_box;
  Eigen::AlignedBox3d bounds;

  int BuildNode(int begin, int end, const std::vector<Vec3>& centroid) {
    Node node;
    Eigen::AlignedBox3d cbox;
    for (int i = begin; i < end; ++i) {
      node.box.extend(tri_box[order[i]]);
      cbox.extend(centroid[order[i]]);
    }
    const int index = static_cast<int>(nodes.size());
    nodes.push_back(node);
    if (end - begin <= 4) {
      nodes[index].begin = begin;
      nodes[index].end = end;
      return index;
    }
    int axis;
    cbox.sizes().maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int x, int y) { return centroid[x][axis] < centroid[y][axis]; });
    const int l = BuildNode(begin, mid, centroid);
    const int r = BuildNode(mid, end, centroid);
    nodes[index].left = l;
    nodes[index].right = r;
    return index;
  }

  // Calls fn(object_triangle) for every object triangle whose box overlaps `box`; stops when fn
  // returns true (and returns true).
  template <typename Fn>
  bool ForOverlapping(const Eigen::AlignedBox3d& box, Fn&& fn) const {
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes[stack[--top]];
      if (!n.box.intersects(box)) continue;
      if (n.left < 0) {
        for (int i = n.begin; i < n.end; ++i) {
          if (tri_box[order[i]].intersects(box) && fn(order[i])) return true;
        }
      } else {
        BIGRASP_CHECK(top + 2 <= 128, "BVH too deep");
        stack[top++] = n.left;
        stack[top++] = n.right;
      }
    }
    return false;
  }
};

MeshCollider::MeshCollider(const TriangleMesh& mesh_O) : impl_(std::make_unique<Impl>()) {
  if (mesh_O.NumTriangles() == 0) Fail("build mesh collider '", mesh_O.source, "': 0 triangles");
  impl_->mesh = mesh_O;
  const size_t n = mesh_O.NumTriangles();
  impl_->tri_box.resize(n);
  std::vector<Vec3> centroid(n);
  for (size_t t = 0; t < n; ++t) {
    Eigen::AlignedBox3d b;
    for (int k = 0; k < 3; ++k) b.extend(mesh_O.Corner(t, k));
    impl_->tri_box[t] = b;
    centroid[t] = (mesh_O.Corner(t, 0) + mesh_O.Corner(t, 1) + mesh_O.Corner(t, 2)) / 3.0;
    impl_->bounds.extend(b);
  }
  impl_->order.resize(n);
  std::iota(impl_->order.begin(), impl_->order.end(), 0);
  impl_->nodes.reserve(2 * n / 2 + 1);
  impl_->BuildNode(0, static_cast<int>(n), centroid);
}

MeshCollider::~MeshCollider() = default;
MeshCollider::MeshCollider(MeshCollider&&) noexcept = default;
MeshCollider& MeshCollider::operator=(MeshCollider&&) noexcept = default;

const TriangleMesh& MeshCollider::mesh() const { return impl_->mesh; }
const Eigen::AlignedBox3d& MeshCollider::bounds() const { return impl_->bounds; }

bool MeshCollider::Intersects(const TriangleMesh& mesh_F, const Pose& X_OF) const {
  const TriangleMesh& obj = impl_->mesh;
  // The vertices in O once (a vertex is shared by about six triangles), and their box: the object
  // triangles whose box meets it are the only ones any triangle of mesh_F can meet. A pair is
  // tested exactly when the two triangles' boxes overlap, as a descent per triangle would test it,
  // so the answer is the same; only the order of the tests differs.
  std::vector<Vec3> v(mesh_F.vertices.size());
  Eigen::AlignedBox3d all;
  for (size_t i = 0; i < v.size(); ++i) {
    v[i] = X_OF * mesh_F.vertices[i];
    all.extend(v[i]);
  }
  if (!impl_->bounds.intersects(all)) return false;
  constexpr size_t kMaxNear = 64;  // more near triangles: descend the BVH per triangle instead
  std::vector<int> near;
  bool many = false;
  impl_->ForOverlapping(all, [&](int o) {
    near.push_back(o);
    many = near.size() > kMaxNear;
    return many;
  });
  if (near.empty()) return false;
  for (size_t t = 0; t < mesh_F.NumTriangles(); ++t) {
    const auto& tri = mesh_F.triangles[t];
    const Vec3 &a0 = v[tri[0]], &a1 = v[tri[1]], &a2 = v[tri[2]];
    Eigen::AlignedBox3d box(a0);
    box.extend(a1);
    box.extend(a2);
    if (!impl_->bounds.intersects(box)) continue;
    auto test = [&](int o) {
      return TrianglesIntersect(a0, a1, a2, obj.Corner(o, 0), obj.Corner(o, 1), obj.Corner(o, 2));
    };
    if (many) {
      if (impl_->ForOverlapping(box, test)) return true;
      continue;
    }
    for (const int o : near) {
      if (impl_->tri_box[o].intersects(box) && test(o)) return true;
    }
  }
  return false;
}

int MeshCollider::CrossingPoints(const TriangleMesh& mesh_F, const Pose& X_OF, std::vector<Vec3>* points_O,
                                 std::vector<int>* object_triangle) const {
  const TriangleMesh& obj = impl_->mesh;
  int count = 0;
  for (size_t t = 0; t < mesh_F.NumTriangles(); ++t) {
    const std::array<Vec3, 3> a = {X_OF * mesh_F.Corner(t, 0), X_OF * mesh_F.Corner(t, 1),
                                   X_OF * mesh_F.Corner(t, 2)};
    Eigen::AlignedBox3d box(a[0]);
    box.extend(a[1]);
    box.extend(a[2]);
    if (!impl_->bounds.intersects(box)) continue;
    impl_->ForOverlapping(box, [&](int o) {
      const std::array<Vec3, 3> b = {obj.Corner(o, 0), obj.Corner(o, 1), obj.Corner(o, 2)};
      double s;
      for (int k = 0; k < 3; ++k) {
        if (SegmentCrossesTriangle(a[k], a[(k + 1) % 3], b[0], b[1], b[2], &s)) {
          points_O->push_back(a[k] + s * (a[(k + 1) % 3] - a[k]));
          object_triangle->push_back(o);
          ++count;
        }
        if (SegmentCrossesTriangle(b[k], b[(k + 1) % 3], a[0], a[1], a[2], &s)) {
          points_O->push_back(b[k] + s * (b[(k + 1) % 3] - b[k]));
          object_triangle->push_back(o);
          ++count;
        }
      }
      return false;
    });
  }
  return count;
}

bool MeshCollider::FirstSegmentHit(const Vec3& a, const Vec3& b, double* s, int* triangle) const {
  const TriangleMesh& obj = impl_->mesh;
  Eigen::AlignedBox3d box(a);
  box.extend(b);
  double best = 2.0;
  int best_tri = -1;
  impl_->ForOverlapping(box, [&](int o) {
    double t;
    if (SegmentCrossesTriangle(a, b, obj.Corner(o, 0), obj.Corner(o, 1), obj.Corner(o, 2), &t) &&
        (t < best || (t == best && o < best_tri))) {
      best = t;
      best_tri = o;
    }
    return false;
  });
  if (best_tri < 0) return false;
  *s = best;
  *triangle = best_tri;
  return true;
}

}  // namespace bigrasp
