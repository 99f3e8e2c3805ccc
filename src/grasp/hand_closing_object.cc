// The object side of fast closing (hand_closing.h, ClosingObject): the object's Embree scene, its
// distance bound grid (coarser cells, then none, when the mesh exceeds the grid's memory cap) and
// its sharp-edge feature points in a dense CSR grid (ClosingObject::ForFeaturesNear).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "grasp/hand_closing.h"
#include "raycast/ray_scene.h"

namespace bigrasp {

ClosingObject::ClosingObject(const TriangleMesh& mesh, const ClosingObjectOptions& options)
    : rays_(std::make_unique<RayScene>(mesh)), bounds_(mesh.Bounds()) {
  if (options.distance_bound) {
    // A mesh too large for the grid's memory cap gets 2x and 4x coarser cells (a looser but still
    // rigorous bound), then no culling at all (correct, slower); never a failed closing.
    DistanceBoundOptions db = options.distance;
    for (int attempt = 0; attempt < 3 && !distance_; ++attempt) {
      try {
        distance_ = std::make_unique<DistanceBoundGrid>(mesh, db);
      } catch (const Error& e) {
        distance_note_ = e.what();
        db.fine_cell *= 2.0;
        db.fine_band = std::max(db.fine_band, 2.0 * db.fine_cell);
        db.coarse_cell *= 2.0;
        db.coarse_band = std::max(db.coarse_band, 2.0 * db.coarse_cell);
      }
    }
  }
  // Edges -> adjacent faces.
  struct EdgeFaces {
    int f0 = -1, f1 = -1, count = 0;
  };
  std::unordered_map<uint64_t, EdgeFaces> edges;
  edges.reserve(mesh.NumTriangles() * 2);
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      uint64_t a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      EdgeFaces& e = edges[(a << 32) | b];
      (e.count == 0 ? e.f0 : e.f1) = static_cast<int>(t);
      ++e.count;
    }
  }
  const double cos_sharp = std::cos(options.sharp_angle);
  std::vector<unsigned char> vertex_used(mesh.vertices.size(), 0);
  for (const auto& [key, e] : edges) {
    bool sharp = e.count != 2;
    if (!sharp) {
      const Vec3 n0 = mesh.FaceNormalScaled(e.f0), n1 = mesh.FaceNormalScaled(e.f1);
      const double d = n0.norm() * n1.norm();
      sharp = d > 0 && n0.dot(n1) < cos_sharp * d;
    }
    if (!sharp) continue;
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
    for (int v : {a, b}) {
      if (!vertex_used[v]) features_.push_back(mesh.vertices[v]);
      vertex_used[v] = 1;
    }
    const Vec3 pa = mesh.vertices[a], pb = mesh.vertices[b];
    const int n = static_cast<int>(std::floor((pb - pa).norm() / options.feature_spacing));
    for (int i = 1; i < n; ++i) features_.push_back(pa + (pb - pa) * (double(i) / n));
  }
  // Dense CSR grid, at most ~2M cells.
  const Vec3 size = bounds_.sizes().cwiseMax(1e-9);
  cell_ = std::max(0.01, std::cbrt(size.prod() / 2e6));
  dims_ = (size / cell_).array().floor().cast<int>() + 1;
  const size_t cells = static_cast<size_t>(dims_.x()) * dims_.y() * dims_.z();
  std::vector<int> cell_of(features_.size());
  cell_start_.assign(cells + 1, 0);
  for (size_t i = 0; i < features_.size(); ++i) {
    const Eigen::Vector3i c =
        ((features_[i] - bounds_.min()) / cell_).array().floor().cast<int>().max(0).min(dims_.array() - 1);
    cell_of[i] = (c.z() * dims_.y() + c.y()) * dims_.x() + c.x();
    ++cell_start_[cell_of[i] + 1];
  }
  for (size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_points_.resize(features_.size());
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < features_.size(); ++i) cell_points_[fill[cell_of[i]]++] = static_cast<int>(i);
}

ClosingObject::~ClosingObject() = default;
ClosingObject::ClosingObject(ClosingObject&&) noexcept = default;
ClosingObject& ClosingObject::operator=(ClosingObject&&) noexcept = default;

}  // namespace bigrasp
