// A uniform 3D grid over points (medial sphere centres) answering "all points within r of p".
#pragma once

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/types.h"

namespace bigrasp {

/// Key of cell (x, y, z) of a grid counted from its lower corner: 21 bits per axis, x in the high
/// bits (shared by SphereGrid and the candidate thinning, candidates.cc). Each coordinate must be
/// below 2^21 (2M cells per axis) or it overlaps the next field; SphereGrid masks its coordinates
/// first (wrapping modulo 2^21; Within filters by distance, so a wrapped cell only costs time).
inline uint64_t PackCellKey21(uint64_t x, uint64_t y, uint64_t z) { return (x << 42) | (y << 21) | z; }

class SphereGrid {
 public:
  SphereGrid() = default;
  /// Grid with cubic cells of edge `cell` > 0 (metres) over points p_O (copied).
  SphereGrid(const std::vector<Vec3>& points, double cell);

  /// Indices i (ascending) of the points with |points[i] - p| <= r. O(cells touched + hits).
  void Within(const Vec3& p, double r, std::vector<int>& out) const;
  std::vector<int> Within(const Vec3& p, double r) const {
    std::vector<int> out;
    Within(p, r, out);
    return out;
  }
  double cell() const { return cell_; }
  size_t size() const { return points_.size(); }

 private:
  uint64_t Key(int64_t x, int64_t y, int64_t z) const;
  std::vector<Vec3> points_;
  double cell_ = 1.0;
  Vec3 origin_ = Vec3::Zero();
  std::vector<int> order_;  // point indices grouped by cell
  std::unordered_map<uint64_t, std::pair<int, int>> cells_;  // key -> [begin, end) in order_
};

}  // namespace bigrasp
