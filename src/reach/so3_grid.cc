#include "reach/so3_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace bigrasp {

So3Grid::So3Grid(int divisions) : n_(divisions) {
  if (divisions < 1 || divisions > 256) {
    Fail("SO(3) grid: orientation divisions ", divisions, " out of range; expected 1..256");
  }
  // Bin b covers u in [-1 + 2b/n, -1 + 2(b+1)/n), u = atan(t) / (pi/4); store the t edges so a
  // lookup needs comparisons only (no atan).
  upper_t_.resize(n_);
  for (int b = 0; b < n_; ++b) upper_t_[b] = std::tan((-1.0 + 2.0 * (b + 1) / n_) * M_PI / 4.0);
  upper_t_[n_ - 1] = std::numeric_limits<double>::infinity();
}

int So3Grid::Bin(double t) const {
  // First bin whose upper edge is above t (the last edge is +inf), i.e. the number of edges <= t:
  // a binary search whose steps are conditional moves, not branches (t is random per pose, so a
  // branch mispredicts half the time; the reach map build looks up three bins per sample).
  if (!(t == t)) return n_ - 1;  // NaN: the last bin, as the search with branches gave
  const double* base = upper_t_.data();
  int len = n_;
  while (len > 1) {
    const int half = len / 2;
    base = base[half - 1] <= t ? base + half : base;
    len -= half;
  }
  return static_cast<int>(base - upper_t_.data()) + (*base <= t ? 1 : 0);
}

int So3Grid::CellOf(const Quat& q) const {
  // Components in (w, x, y, z) order.
  double a[4] = {q.w(), q.x(), q.y(), q.z()};
  int m = 0;
  double best = std::abs(a[0]);
  for (int i = 1; i < 4; ++i) {
    const double v = std::abs(a[i]);
    if (v > best) {
      best = v;
      m = i;
    }
  }
  if (!(best > 0.0)) return 0;  // zero or NaN quaternion: a defined cell, never out of range
  const double inv = (a[m] > 0.0 ? 1.0 : -1.0) / best;
  int cell = m;
  for (int i = 0; i < 4; ++i) {
    if (i == m) continue;
    cell = cell * n_ + Bin(a[i] * inv);  // t = a_i / a_m in [-1, 1]
  }
  return cell;
}

Quat So3Grid::CellCenter(int cell) const {
  int b[3];
  for (int k = 2; k >= 0; --k) {
    b[k] = cell % n_;
    cell /= n_;
  }
  const int m = cell;
  double a[4];
  a[m] = 1.0;
  int k = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == m) continue;
    const double u = -1.0 + (2.0 * b[k] + 1.0) / n_;
    a[i] = std::tan(u * M_PI / 4.0);
    ++k;
  }
  Quat q(a[0], a[1], a[2], a[3]);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return q;
}

}  // namespace bigrasp
