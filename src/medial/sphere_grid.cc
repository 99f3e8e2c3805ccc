#include "medial/sphere_grid.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"

namespace bigrasp {

uint64_t SphereGrid::Key(int64_t x, int64_t y, int64_t z) const {
  // 21 bits per axis (cells are counted from the lower corner; 2M cells per axis).
  return PackCellKey21(static_cast<uint64_t>(x & 0x1FFFFF), static_cast<uint64_t>(y & 0x1FFFFF),
                       static_cast<uint64_t>(z & 0x1FFFFF));
}

SphereGrid::SphereGrid(const std::vector<Vec3>& points, double cell) : points_(points), cell_(cell) {
  BIGRASP_CHECK(cell > 0, "grid cell must be > 0, got ", cell);
  if (points_.empty()) return;
  Eigen::AlignedBox3d box;
  for (const auto& p : points_) box.extend(p);
  origin_ = box.min();
  std::vector<uint64_t> key(points_.size());
  for (size_t i = 0; i < points_.size(); ++i) {
    const Vec3 q = (points_[i] - origin_) / cell_;
    key[i] = Key(static_cast<int64_t>(q.x()), static_cast<int64_t>(q.y()), static_cast<int64_t>(q.z()));
  }
  order_.resize(points_.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return key[a] < key[b]; });
  for (size_t i = 0; i < order_.size();) {
    size_t j = i;
    while (j < order_.size() && key[order_[j]] == key[order_[i]]) ++j;
    cells_.emplace(key[order_[i]], std::make_pair(static_cast<int>(i), static_cast<int>(j)));
    i = j;
  }
}

void SphereGrid::Within(const Vec3& p, double r, std::vector<int>& out) const {
  out.clear();
  if (points_.empty()) return;
  const Vec3 lo = (p - Vec3::Constant(r) - origin_) / cell_, hi = (p + Vec3::Constant(r) - origin_) / cell_;
  const int64_t x0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor(lo.x())));
  const int64_t y0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor(lo.y())));
  const int64_t z0 = std::max<int64_t>(0, static_cast<int64_t>(std::floor(lo.z())));
  const int64_t x1 = static_cast<int64_t>(std::floor(hi.x())), y1 = static_cast<int64_t>(std::floor(hi.y())),
                z1 = static_cast<int64_t>(std::floor(hi.z()));
  const double r2 = r * r;
  for (int64_t x = x0; x <= x1; ++x) {
    for (int64_t y = y0; y <= y1; ++y) {
      for (int64_t z = z0; z <= z1; ++z) {
        auto it = cells_.find(Key(x, y, z));
        if (it == cells_.end()) continue;
        for (int k = it->second.first; k < it->second.second; ++k) {
          const int i = order_[k];
          if ((points_[i] - p).squaredNorm() <= r2) out.push_back(i);
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace bigrasp
