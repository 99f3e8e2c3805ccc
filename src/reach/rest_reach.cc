#include "reach/rest_reach.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace bigrasp {
namespace {

// A rotation R with R^T e_z = u (its third row is u): one point of u's fibre. Rows r1, r2, u form
// a right-handed orthonormal basis (r1 x r2 = u).
Mat3 FibreStart(const Vec3& u) {
  const Vec3 helper = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 r1 = (helper - helper.dot(u) * u).normalized();
  Mat3 R;
  R.row(0) = r1.transpose();
  R.row(1) = u.cross(r1).transpose();
  R.row(2) = u.transpose();
  return R;
}

}  // namespace

Vec3 RestReachMap::SphereDirection(int face, double a, double b) const {
  const int m = face / 2;
  Vec3 v;
  v[m] = face % 2 == 0 ? 1.0 : -1.0;
  v[(m + 1) % 3] = std::tan(a * M_PI / 4);
  v[(m + 2) % 3] = std::tan(b * M_PI / 4);
  return v.normalized();
}

int RestReachMap::SphereCell(const Vec3& u) const {
  int m = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(u[i]) > std::abs(u[m])) m = i;
  const int face = 2 * m + (u[m] < 0 ? 1 : 0);
  const double den = std::abs(u[m]);
  auto bin = [&](double t) {
    const double a = std::atan(t / den) / (M_PI / 4);  // [-1, 1]
    return std::clamp(static_cast<int>(std::floor((a + 1) * 0.5 * n_)), 0, n_ - 1);
  };
  return (face * n_ + bin(u[(m + 1) % 3])) * n_ + bin(u[(m + 2) % 3]);
}

RestReachMap::RestReachMap(const ReachMap& base_map, const RestReachOptions& options) : options_(options) {
  if (options.sphere_divisions < 1 || options.sphere_divisions > 256)
    Fail("rest reach: sphere_divisions must be in 1..256 (got ", options.sphere_divisions, ")");
  if (options.yaw_steps < 1) Fail("rest reach: yaw_steps must be >= 1 (got ", options.yaw_steps, ")");
  n_ = options.sphere_divisions;
  const ReachGrid& grid = base_map.grid();
  const auto dims = grid.dims();
  nz_ = dims[2];
  words_ = (nz_ + 63) / 64;
  z0_ = grid.lower.z();
  cell_ = grid.cell_size;
  const So3Grid& so3 = base_map.so3();
  const uint64_t n_ori = static_cast<uint64_t>(so3.num_cells());

  // Per orientation cell: the z cells some (ix, iy) reaches.
  std::vector<uint64_t> by_ori(n_ori * words_, 0);
  for (const auto& [key, count] : base_map.SortedCells()) {
    if (count < options.min_count) continue;
    const uint64_t o = key % n_ori;
    const int iz = static_cast<int>((key / n_ori) % static_cast<uint64_t>(nz_));
    by_ori[o * words_ + iz / 64] |= uint64_t{1} << (iz % 64);
  }
  std::vector<Mat3> yaws(static_cast<size_t>(options.yaw_steps));
  for (int k = 0; k < options.yaw_steps; ++k)
    yaws[k] = Eigen::AngleAxisd(2 * M_PI * k / options.yaw_steps, Vec3::UnitZ()).toRotationMatrix();
  // Z(u): the union over the fibre's yaws of the orientation cells' z cells.
  auto fibre = [&](const Vec3& u, uint64_t* out) {
    std::fill(out, out + words_, 0);
    const Mat3 R = FibreStart(u);
    for (const Mat3& Rz : yaws) {
      const uint64_t o = static_cast<uint64_t>(so3.CellOf(Mat3(Rz * R)));
      for (int w = 0; w < words_; ++w) out[w] |= by_ori[o * words_ + w];
    }
  };
  const int nv = n_ + 1;
  std::vector<uint64_t> corner(static_cast<size_t>(6) * nv * nv * words_);
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < nv; ++i)
      for (int j = 0; j < nv; ++j)
        fibre(SphereDirection(f, -1.0 + 2.0 * i / n_, -1.0 + 2.0 * j / n_),
              &corner[((static_cast<size_t>(f) * nv + i) * nv + j) * words_]);
  mask_.assign(static_cast<size_t>(num_sphere_cells()) * words_, 0);
  std::vector<uint64_t> centre(static_cast<size_t>(words_));
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) {
        fibre(SphereDirection(f, -1.0 + (2.0 * i + 1) / n_, -1.0 + (2.0 * j + 1) / n_), centre.data());
        uint64_t* m = &mask_[((static_cast<size_t>(f) * n_ + i) * n_ + j) * words_];
        for (int w = 0; w < words_; ++w) {
          uint64_t v = centre[w];
          for (const int di : {0, 1})
            for (const int dj : {0, 1}) v &= corner[((static_cast<size_t>(f) * nv + i + di) * nv + j + dj) * words_ + w];
          m[w] = v;
        }
      }
}

bool RestReachMap::Reachable(const Pose& X_SC, double h_min, double h_max) const {
  const Vec3 u_C = X_SC.linear().row(2).transpose();  // R_SC^T e_z: up, seen from C
  const double z = X_SC.translation().z();
  const double lo = (h_min + z - z0_) / cell_, hi = (h_max + z - z0_) / cell_;
  if (!(hi >= 0) || !(lo < nz_)) return false;  // also NaN
  const int iz_lo = std::max(0, static_cast<int>(std::floor(lo)));
  const int iz_hi = std::min(nz_ - 1, static_cast<int>(std::floor(hi)));
  const uint64_t* m = &mask_[static_cast<size_t>(SphereCell(u_C)) * words_];
  for (int iz = iz_lo; iz <= iz_hi; ++iz)
    if (m[iz / 64] >> (iz % 64) & 1u) return true;
  return false;
}

int RestReachMap::reached_sphere_cells() const {
  int n = 0;
  for (int c = 0; c < num_sphere_cells(); ++c) {
    bool any = false;
    for (int w = 0; w < words_; ++w) any = any || mask_[static_cast<size_t>(c) * words_ + w] != 0;
    n += any ? 1 : 0;
  }
  return n;
}

}  // namespace bigrasp
