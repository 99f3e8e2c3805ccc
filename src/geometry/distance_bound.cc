#include "geometry/distance_bound.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "core/error.h"

namespace bigrasp {
namespace {

// Margin subtracted from every stored distance so that float rounding (of the stored value, of the
// query's corner distances) never lifts the bound above the truth. Rounding errors are ~1e-9 m for
// objects of a few metres; 1e-6 m is far above them and far below any geometric tolerance.
constexpr double kStoreMargin = 1e-6;
constexpr uint16_t kMaxCode = 65535;
// Relative growth of the voxels in the coarse overlap test (rounding may only add marks).
constexpr double kOverlapSlack = 1e-9;
// Widening (metres) of the per-row raster intervals against rounding in their computation.
constexpr double kRowSlack = 1e-9;

struct Tri {
  Vec3 a, b, c;
  Vec3 n;     // (b - a) x (c - a)
  double nn;  // n . n; 0 for a degenerate triangle
  Vec3 lo, hi;
  // For the fast distance: edges from a, their dot products, the unit normal.
  Vec3 ab, ac, unit_n;
  double ab2, ac2, abac, bc2;
  bool fast;  // false for (near-)degenerate triangles: use the edge-based fallback
};

double SegmentDistanceSquared(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + t * ab)).squaredNorm();
}

// Squared distance from p to triangle t (Ericson, Real-Time Collision Detection 5.1.5, by Voronoi
// regions). The face region returns the squared distance to the plane, which is never above the
// true distance; a misclassification by rounding happens only within ~eps |ap| / sin(angle) <= 1e-8 m
// of a region boundary, where the two answers agree to that. A sliver (!t.fast: the sine of some angle
// <= 1e-8) takes the distance to its three edges instead: its inradius is <= 0.5e-8 x its longest
// edge, so that overestimates by < 1e-8 m for triangles under a metre (kStoreMargin is 1e-6 m).
double PointTriangleDistanceSquared(const Vec3& p, const Tri& t) {
  if (!t.fast) {
    return std::min({SegmentDistanceSquared(p, t.a, t.b), SegmentDistanceSquared(p, t.b, t.c),
                     SegmentDistanceSquared(p, t.c, t.a)});
  }
  const Vec3 ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vec3 bp = p - t.b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return (ap - v * ab).squaredNorm();
  }
  const Vec3 cp = p - t.c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return (ap - w * ac).squaredNorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - w * (t.c - t.b)).squaredNorm();
  }
  const double s = t.unit_n.dot(ap);
  return s * s;
}

// The same distance with the dot products of the Voronoi tests derived from two per point (d3..d6
// follow from d1, d2 and the triangle's constants) and squared distances by Pythagoras. The
// cancellation in |ap|^2 - proj^2 costs ~1e-16 |ap|^2 in the square, i.e. <= 1.5e-8 |ap| in the distance
// (|ap| <= a few metres within the memory cap), far below kStoreMargin.
// Inputs: ap = p - a split as d1 = ab.ap, d2 = ac.ap, ap2 = |ap|^2, plane = unit_n.ap (the raster
// updates them incrementally along a node row). Only for t.fast triangles.
inline double FastPointTriangleDistanceSquared(double d1, double d2, double ap2, double plane, const Tri& t) {
  if (d1 <= 0 && d2 <= 0) return ap2;  // vertex a
  const double d3 = d1 - t.ab2, d4 = d2 - t.abac;
  if (d3 >= 0 && d4 <= d3) return std::max(0.0, ap2 - 2 * d1 + t.ab2);  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return std::max(0.0, ap2 - d1 * d1 / t.ab2);  // edge ab
  const double d5 = d1 - t.abac, d6 = d2 - t.ac2;
  if (d6 >= 0 && d5 <= d6) return std::max(0.0, ap2 - 2 * d2 + t.ac2);  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return std::max(0.0, ap2 - d2 * d2 / t.ac2);  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {  // edge bc
    const double bp2 = ap2 - 2 * d1 + t.ab2, e = d4 - d3;
    return std::max(0.0, bp2 - e * e / t.bc2);
  }
  return plane * plane;  // face: distance to the plane (never above the truth)
}

// Separating-axis test (Akenine-Moeller): does triangle t meet the cube of half-width `half` centred
// at `centre`? Axes: the cube's 3 normals, the triangle normal, the 9 edge x cube-axis products. A
// (near-)zero axis never separates, so degenerate triangles and rounding err toward "overlaps".
bool TriangleOverlapsCube(const Tri& t, const Vec3& centre, double half) {
  const Vec3 v0 = t.a - centre, v1 = t.b - centre, v2 = t.c - centre;
  auto separated = [&](const Vec3& axis) {
    const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
    const double r = half * axis.cwiseAbs().sum() * (1 + 1e-12);
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  for (int k = 0; k < 3; ++k) {
    if (std::min({v0[k], v1[k], v2[k]}) > half || std::max({v0[k], v1[k], v2[k]}) < -half) return false;
  }
  if (separated(t.n)) return false;
  const Vec3 e[3] = {v1 - v0, v2 - v1, v0 - v2};
  for (const Vec3& edge : e) {
    for (int k = 0; k < 3; ++k) {
      if (separated(edge.cross(Vec3::Unit(k)))) return false;
    }
  }
  return true;
}

inline double BoxDistanceSquared(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 gap = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return gap.squaredNorm();
}

// floor / ceil to int for |x| < 2^31 (std::floor is a library call without SSE4.1).
inline int FloorInt(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}
inline int CeilInt(double x) {
  const int i = static_cast<int>(x);
  return i + (x > i);
}

// A float <= x (x >= 0): float rounding moves by at most 2^-24 relative, so shrinking by 2^-23 first
// keeps the result below x (at most ~2 ulp low).
inline float FloatDown(double x) { return static_cast<float>(x * (1.0 - 0x1.0p-23)); }

// Code of a stored lower bound d of a node's distance: kMaxCode for d >= band (">= band"), else
// floor((d - margin) / step) in [0, kMaxCode - 1]. step <= (band - margin) / kMaxCode, so every code
// decodes (code * step, in float) to at most d - margin + float rounding (~1e-7 relative).
uint16_t Encode(double d, double band, float step) {
  if (d >= band) return kMaxCode;
  const double q = (d - kStoreMargin) / static_cast<double>(step);
  if (!(q > 0)) return 0;
  if (q >= kMaxCode - 1) return kMaxCode - 1;
  return static_cast<uint16_t>(q);  // truncation = floor for q > 0
}

template <typename F>
void RunIn(int num_threads, F&& f) {
  if (num_threads > 0) {
    tbb::task_arena arena(num_threads);
    arena.execute(f);
  } else {
    f();
  }
}

// Megabytes with 3 significant digits, for messages.
std::string Mb(double bytes) {
  std::ostringstream os;
  os.precision(3);
  os << bytes / (1024.0 * 1024.0);
  return os.str();
}
std::string Short(double x) {
  std::ostringstream os;
  os.precision(3);
  os << x;
  return os.str();
}

}  // namespace

DistanceBoundGrid::DistanceBoundGrid(const TriangleMesh& mesh_O, const DistanceBoundOptions& opts) : opts_(opts) {
  const std::string what = "distance bound grid for '" + mesh_O.source + "'";
  if (mesh_O.NumTriangles() == 0) Fail(what, ": 0 triangles; expected a non-empty triangle mesh");
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(opts.fine_cell) || !positive(opts.fine_band) || opts.fine_band < opts.fine_cell) {
    Fail(what, ": fine_cell ", opts.fine_cell, " m and fine_band ", opts.fine_band,
         " m; expected 0 < fine_cell <= fine_band");
  }
  if (!positive(opts.coarse_cell) || !positive(opts.coarse_band) || opts.coarse_band < opts.coarse_cell ||
      opts.coarse_band > 100 * opts.coarse_cell) {
    Fail(what, ": coarse_cell ", opts.coarse_cell, " m and coarse_band ", opts.coarse_band,
         " m; expected 0 < coarse_cell <= coarse_band <= 100 coarse_cell");
  }
  const int nv = static_cast<int>(mesh_O.vertices.size());
  std::vector<Tri> tris(mesh_O.NumTriangles());
  for (size_t i = 0; i < tris.size(); ++i) {
    const Eigen::Vector3i& f = mesh_O.triangles[i];
    for (int k = 0; k < 3; ++k) {
      if (f[k] < 0 || f[k] >= nv) Fail(what, ": triangle ", i, " has vertex index ", f[k], " of ", nv);
    }
    Tri& t = tris[i];
    t.a = mesh_O.vertices[f[0]];
    t.b = mesh_O.vertices[f[1]];
    t.c = mesh_O.vertices[f[2]];
    if (!t.a.allFinite() || !t.b.allFinite() || !t.c.allFinite()) {
      Fail(what, ": triangle ", i, " has a non-finite vertex");
    }
    t.n = (t.b - t.a).cross(t.c - t.a);
    t.nn = t.n.squaredNorm();
    t.lo = t.a.cwiseMin(t.b).cwiseMin(t.c);
    t.hi = t.a.cwiseMax(t.b).cwiseMax(t.c);
    t.ab = t.b - t.a;
    t.ac = t.c - t.a;
    t.ab2 = t.ab.squaredNorm();
    t.ac2 = t.ac.squaredNorm();
    t.abac = t.ab.dot(t.ac);
    t.bc2 = (t.c - t.b).squaredNorm();
    // Well-shaped enough that the divisions and the unit normal are accurate (sine of every angle
    // above 1e-8); slivers and zero-area triangles take the edge-based path.
    t.fast = t.nn > 1e-16 * t.ab2 * t.ac2 && t.nn > 1e-16 * t.ab2 * t.bc2 && t.nn > 1e-16 * t.ac2 * t.bc2;
    t.unit_n = t.fast ? Vec3(t.n / std::sqrt(t.nn)) : Vec3::Zero();
    bounds_.extend(t.lo);
    bounds_.extend(t.hi);
  }

  h_ = opts.fine_cell;
  inv_h_ = 1.0 / h_;
  const double band = opts.fine_band;
  fine_step_ = FloatDown((band - kStoreMargin) / kMaxCode);
  // A cell of an unstored block has 8 corners >= band, the nearest within h sqrt(3)/2.
  fine_floor_ = FloatDown(std::max(0.0, band - kStoreMargin - 0.5 * std::sqrt(3.0) * h_ * (1 + 1e-6)));
  v_ = opts.coarse_cell;
  inv_v_ = 1.0 / v_;
  const double cband = opts.coarse_band;
  coarse_step_ = FloatDown((cband - kStoreMargin) / kMaxCode);

  // ---- Lattice sizes and the memory cap (checked before any large allocation).
  const Vec3 ext = bounds_.sizes();
  fine_origin_ = bounds_.min().array() - (band + h_);
  coarse_origin_ = bounds_.min().array() - (cband + v_);
  Eigen::Vector3d fine_blocks_d, coarse_cells_d;
  for (int k = 0; k < 3; ++k) {
    fine_blocks_d[k] = std::ceil(std::ceil((ext[k] + 2 * (band + h_)) * inv_h_) / kBlock);
    coarse_cells_d[k] = std::ceil((ext[k] + 2 * (cband + v_)) * inv_v_);
  }
  const double num_blocks_d = fine_blocks_d.prod();
  const double coarse_nodes_d = (coarse_cells_d.array() + 1).prod();
  // Block table + unique-block table + candidate flags; coarse codes + marks + two gap passes.
  const double fixed_bytes = num_blocks_d * (4 + 4 + 1) + coarse_nodes_d * (2 + 1 + 2 + 2);
  if (!(fixed_bytes <= static_cast<double>(opts.max_bytes)) || !(num_blocks_d < 2147483647.0)) {
    Fail(what, ": grids for a ", Short(ext.x()), " x ", Short(ext.y()), " x ", Short(ext.z()), " m mesh need more than ",
         Mb(fixed_bytes), " MB (limit ", Mb(static_cast<double>(opts.max_bytes)),
         " MB); raise fine_cell/coarse_cell or max_bytes");
  }
  fine_blocks_ = fine_blocks_d.cast<int>();
  fine_cells_ = fine_blocks_d * kBlock;
  const Eigen::Vector3i nc = coarse_cells_d.cast<int>();
  coarse_nodes_ = nc.array() + 1;
  const int nbx = fine_blocks_.x(), nby = fine_blocks_.y(), nbz = fine_blocks_.z();
  const size_t num_blocks = static_cast<size_t>(nbx) * nby * nbz;
  const double block_w = kBlock * h_;
  const double block_reach = band + 0.5 * std::sqrt(3.0) * block_w;  // band + block half-diagonal

  RunIn(opts.num_threads, [&] {
    // ---- Fine: which 8^3-node blocks each triangle can reach (distance from the block centre to the
    // triangle <= band + half-diagonal), as sorted (block, triangle) pairs.
    const int nt = static_cast<int>(tris.size());
    constexpr int kChunk = 1024;
    const int num_chunks = (nt + kChunk - 1) / kChunk;
    // Within a block, triangles nearest to its centre come first, so that the box-distance cull in
    // the raster below rejects most farther triangles.
    struct Pair {
      uint32_t block;
      float centre_distance2;
      uint32_t tri;
      bool operator<(const Pair& o) const {
        if (block != o.block) return block < o.block;
        if (centre_distance2 != o.centre_distance2) return centre_distance2 < o.centre_distance2;
        return tri < o.tri;
      }
    };
    std::vector<std::vector<Pair>> chunk_pairs(num_chunks);
    tbb::parallel_for(0, num_chunks, [&](int ch) {
      std::vector<Pair>& out = chunk_pairs[ch];
      for (int ti = ch * kChunk; ti < std::min(nt, (ch + 1) * kChunk); ++ti) {
        const Tri& t = tris[ti];
        Eigen::Vector3i b0, b1;
        for (int k = 0; k < 3; ++k) {
          b0[k] = std::max(0, static_cast<int>(std::floor((t.lo[k] - band - fine_origin_[k]) / block_w)));
          b1[k] = std::min(fine_blocks_[k] - 1,
                           static_cast<int>(std::floor((t.hi[k] + band - fine_origin_[k]) / block_w)));
        }
        for (int z = b0.z(); z <= b1.z(); ++z) {
          for (int y = b0.y(); y <= b1.y(); ++y) {
            for (int x = b0.x(); x <= b1.x(); ++x) {
              const Vec3 centre = fine_origin_ + (Vec3(x, y, z).array() + 0.5).matrix() * block_w;
              const double e = PointTriangleDistanceSquared(centre, t);
              if (e > block_reach * block_reach * (1 + 1e-9)) continue;
              const uint32_t id = static_cast<uint32_t>((static_cast<size_t>(z) * nby + y) * nbx + x);
              out.push_back({id, static_cast<float>(e), static_cast<uint32_t>(ti)});
            }
          }
        }
      }
    });
    std::vector<Pair> pairs;
    for (auto& c : chunk_pairs) pairs.insert(pairs.end(), c.begin(), c.end());
    chunk_pairs.clear();
    tbb::parallel_sort(pairs.begin(), pairs.end());  // total order on (block, distance, triangle)
    // Unique blocks (the build's own 8^3-node blocks, no shared layer).
    std::vector<int32_t> unique_table(num_blocks, kNoBlock);
    std::vector<uint32_t> unique_ids;
    std::vector<size_t> unique_begin;
    for (size_t i = 0; i < pairs.size(); ++i) {
      const uint32_t id = pairs[i].block;
      if (unique_ids.empty() || unique_ids.back() != id) {
        unique_table[id] = static_cast<int32_t>(unique_ids.size());
        unique_ids.push_back(id);
        unique_begin.push_back(i);
      }
    }
    unique_begin.push_back(pairs.size());
    const size_t nu = unique_ids.size();
    // Stored blocks are the unique blocks and their -x/-y/-z neighbours (whose shared layer they feed).
    std::vector<uint8_t> candidate(num_blocks, 0);
    for (uint32_t id : unique_ids) {
      const int x = id % nbx, y = (id / nbx) % nby, z = id / (static_cast<uint32_t>(nbx) * nby);
      for (int dz = 0; dz <= std::min(1, z); ++dz) {
        for (int dy = 0; dy <= std::min(1, y); ++dy) {
          for (int dx = 0; dx <= std::min(1, x); ++dx) {
            candidate[(static_cast<size_t>(z - dz) * nby + (y - dy)) * nbx + (x - dx)] = 1;
          }
        }
      }
    }
    std::vector<uint32_t> cand_ids;
    for (size_t id = 0; id < num_blocks; ++id) {
      if (candidate[id]) cand_ids.push_back(static_cast<uint32_t>(id));
    }
    candidate.clear();
    candidate.shrink_to_fit();
    const double need = fixed_bytes + static_cast<double>(nu) * kBlock * kBlock * kBlock * 4 +
                        static_cast<double>(cand_ids.size()) * kBlockNodes * 2;
    if (!(need <= static_cast<double>(opts.max_bytes))) {
      Fail(what, ": the fine grid (cell ", h_, " m, band ", band, " m) needs ", Mb(need), " MB (limit ",
           Mb(static_cast<double>(opts.max_bytes)), " MB); raise fine_cell or max_bytes");
    }

    // ---- Fine: exact squared distances at the nodes of each unique block, minimum over its triangles.
    constexpr int kUniqueNodes = kBlock * kBlock * kBlock;
    const float band2 = static_cast<float>(band * band);
    const double reach = band * (1 + 1e-9);  // raster range: rounding must not drop a node at d ~ band
    std::vector<float> unique_d2(nu * kUniqueNodes, band2);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nu, 4), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t u = r.begin(); u != r.end(); ++u) {
        const uint32_t id = unique_ids[u];
        const Eigen::Vector3i base(static_cast<int>(id % nbx) * kBlock, static_cast<int>((id / nbx) % nby) * kBlock,
                                   static_cast<int>(id / (static_cast<uint32_t>(nbx) * nby)) * kBlock);
        float* d2 = &unique_d2[u * kUniqueNodes];
        for (size_t pi = unique_begin[u]; pi < unique_begin[u + 1]; ++pi) {
          const Tri& t = tris[pairs[pi].tri];
          Eigen::Vector3i i0, i1;
          for (int k = 0; k < 3; ++k) {
            i0[k] = std::max(base[k], CeilInt((t.lo[k] - reach - fine_origin_[k]) * inv_h_));
            i1[k] = std::min(base[k] + kBlock - 1,
                             FloorInt((t.hi[k] + reach - fine_origin_[k]) * inv_h_));
          }
          // Each node row (fixed y, z) is clipped to the x interval that can lie within the band: the
          // box grown by a ball of radius `reach`, and (well-shaped triangles only) the slab
          // |n.(p - a)| <= reach |n|; both contain every point within reach of the triangle. Rounding
          // of the ends is ~1e-10 m in distance, harmless: such a node has d ~ B, and ">= B" decodes
          // to B - 1e-6.
          const double nlen = std::sqrt(t.nn);
          const double slab = reach * nlen;
          for (int z = i0.z(); z <= i1.z(); ++z) {
            const double pz = fine_origin_.z() + z * h_;
            const double gz = std::max(0.0, std::max(t.lo.z() - pz, pz - t.hi.z()));
            for (int y = i0.y(); y <= i1.y(); ++y) {
              const double py = fine_origin_.y() + y * h_;
              const double gy = std::max(0.0, std::max(t.lo.y() - py, py - t.hi.y()));
              const double gyz = gy * gy + gz * gz;
              if (gyz > reach * reach) continue;
              const double xr = std::sqrt(reach * reach - gyz);
              double xlo = t.lo.x() - xr, xhi = t.hi.x() + xr;
              if (t.fast) {  // slivers' normals are too inaccurate for a slab
                const double c0 = t.n.y() * (py - t.a.y()) + t.n.z() * (pz - t.a.z());
                if (std::abs(t.n.x()) > 1e-9 * nlen) {
                  double s0 = t.a.x() + (-slab - c0) / t.n.x(), s1 = t.a.x() + (slab - c0) / t.n.x();
                  if (s0 > s1) std::swap(s0, s1);
                  xlo = std::max(xlo, s0);
                  xhi = std::min(xhi, s1);
                } else if (std::abs(c0) > slab * (1 + 1e-9)) {
                  continue;
                }
              }
              const int x0 = std::max(i0.x(), CeilInt((xlo - kRowSlack - fine_origin_.x()) * inv_h_));
              const int x1 = std::min(i1.x(), FloorInt((xhi + kRowSlack - fine_origin_.x()) * inv_h_));
              if (x0 > x1) continue;
              float* row = d2 + ((z - base.z()) * kBlock + (y - base.y())) * kBlock - base.x();
              // Row constants of the kernel's inputs (ap = p - a; only x varies along the row).
              const double apy = py - t.a.y(), apz = pz - t.a.z();
              const double d1_yz = t.ab.y() * apy + t.ab.z() * apz, d2_yz = t.ac.y() * apy + t.ac.z() * apz;
              const double ap2_yz = apy * apy + apz * apz;
              const double plane_yz = t.unit_n.y() * apy + t.unit_n.z() * apz;
              for (int x = x0; x <= x1; ++x) {
                const double px = fine_origin_.x() + x * h_;
                const double apx = px - t.a.x();
                const double gx = std::max(0.0, std::max(t.lo.x() - px, px - t.hi.x()));
                const double plane = plane_yz + t.unit_n.x() * apx;
                // Distances to the triangle's box and plane are lower bounds: skip when neither can
                // improve the node (the float rounding of the test is covered by kStoreMargin).
                if (static_cast<float>(std::max(gx * gx + gyz, plane * plane)) >= row[x]) continue;
                const double e2 = t.fast ? FastPointTriangleDistanceSquared(d1_yz + t.ab.x() * apx, d2_yz + t.ac.x() * apx,
                                                                            ap2_yz + apx * apx, plane, t)
                                         : PointTriangleDistanceSquared(Vec3(px, py, pz), t);
                const float e = static_cast<float>(e2);
                if (e < row[x]) row[x] = e;
              }
            }
          }
        }
      }
    });
    pairs.clear();
    pairs.shrink_to_fit();

    // ---- Fine: stored 9^3-node blocks (with the +x/+y/+z shared layer), codes; drop all->=B blocks.
    // Codes of the unique nodes (one sqrt and one division each), then the stored blocks copy them.
    std::vector<uint16_t> unique_codes(unique_d2.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, unique_d2.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t q = r.begin(); q != r.end(); ++q) {
        const float e = unique_d2[q];
        // An untouched node (no triangle within the band) keeps band2 and means ">= band".
        unique_codes[q] = e >= band2 ? kMaxCode : Encode(std::sqrt(static_cast<double>(e)), band, fine_step_);
      }
    });
    unique_d2.clear();
    unique_d2.shrink_to_fit();
    // Copies unique nodes x0 .. x0 + kBlock (one stored-block row) at (y, z) into out.
    auto copy_row = [&](int x0, int gy, int gz, uint16_t* out) {
      const int bx = x0 / kBlock, by = gy / kBlock, bz = gz / kBlock;
      const size_t in_block = (static_cast<size_t>(gz - bz * kBlock) * kBlock + (gy - by * kBlock)) * kBlock;
      for (int part = 0; part < 2; ++part) {  // the block's 8 own nodes, then the +x neighbour's first
        const int n = part == 0 ? kBlock : 1;
        uint16_t* o = out + part * kBlock;
        const int32_t s = (bx + part < nbx && by < nby && bz < nbz)
                              ? unique_table[(static_cast<size_t>(bz) * nby + by) * nbx + bx + part]
                              : kNoBlock;
        if (s == kNoBlock) {
          std::fill(o, o + n, kMaxCode);
        } else {
          std::copy_n(&unique_codes[static_cast<size_t>(s) * kUniqueNodes + in_block], n, o);
        }
      }
    };
    const size_t ncand = cand_ids.size();
    std::vector<uint16_t> cand_codes(ncand * kBlockNodes);
    std::vector<uint8_t> keep(ncand, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, ncand, 16), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t ci = r.begin(); ci != r.end(); ++ci) {
        const uint32_t id = cand_ids[ci];
        const int x0 = static_cast<int>(id % nbx) * kBlock, y0 = static_cast<int>((id / nbx) % nby) * kBlock,
                  z0 = static_cast<int>(id / (static_cast<uint32_t>(nbx) * nby)) * kBlock;
        uint16_t* out = &cand_codes[ci * kBlockNodes];
        for (int z = 0; z < kBlockSide; ++z) {
          for (int y = 0; y < kBlockSide; ++y) copy_row(x0, y0 + y, z0 + z, out + (z * kBlockSide + y) * kBlockSide);
        }
        bool any = false;
        for (int q = 0; q < kBlockNodes; ++q) any = any || out[q] < kMaxCode;
        keep[ci] = any;
      }
    });
    block_table_.assign(num_blocks, kNoBlock);
    size_t nkeep = 0;
    for (size_t ci = 0; ci < ncand; ++ci) nkeep += keep[ci];
    fine_block_codes_.resize(nkeep * kBlockNodes);
    size_t slot = 0;
    for (size_t ci = 0; ci < ncand; ++ci) {
      if (!keep[ci]) continue;
      block_table_[cand_ids[ci]] = static_cast<int32_t>(slot);
      std::copy_n(&cand_codes[ci * kBlockNodes], kBlockNodes, &fine_block_codes_[slot * kBlockNodes]);
      ++slot;
    }
  });

  // ---- Coarse: mark the voxels (coarse cells) that a triangle overlaps (separating-axis test with the
  // box grown by kOverlapSlack, so rounding can only add marks); every surface point lies in a marked
  // voxel, so the distance to the nearest marked voxel box is a lower bound of the distance to the
  // surface.
  const int cx = nc.x(), cy = nc.y(), cz = nc.z();
  const int nx = cx + 1, ny = cy + 1, nz = cz + 1;
  std::vector<uint8_t> marks(static_cast<size_t>(cx) * cy * cz, 0);
  const double grow = kOverlapSlack * v_;
  const double half = 0.5 * v_ + grow;
  for (const Tri& t : tris) {
    Eigen::Vector3i v0, v1;
    for (int k = 0; k < 3; ++k) {
      v0[k] = std::max(0, FloorInt((t.lo[k] - grow - coarse_origin_[k]) * inv_v_));
      v1[k] = std::min(nc[k] - 1, FloorInt((t.hi[k] + grow - coarse_origin_[k]) * inv_v_));
    }
    const bool one = v0 == v1;  // the triangle's box lies in one voxel: no test needed
    for (int z = v0.z(); z <= v1.z(); ++z) {
      for (int y = v0.y(); y <= v1.y(); ++y) {
        for (int x = v0.x(); x <= v1.x(); ++x) {
          uint8_t& m = marks[(static_cast<size_t>(z) * cy + y) * cx + x];
          if (m) continue;
          const Vec3 centre = coarse_origin_ + (Vec3(x, y, z).array() + 0.5).matrix() * v_;
          if (one || TriangleOverlapsCube(t, centre, half)) m = 1;
        }
      }
    }
  }
  // Separable exact distance (in voxel units, squared, integer) from each node to the nearest marked
  // voxel box: the per-axis gap between node i and voxel a (spanning nodes a..a+1) is
  // max(0, a - i, i - a - 1). Gaps beyond the band window W saturate.
  const int W = static_cast<int>(std::ceil(cband * inv_v_)) + 1;  // <= 101 (options check)
  const int inf = W * W;  // any squared gap >= W^2 means >= band; sums stay < 3 W^2 < 32768
  auto gap = [](int node, int vox) { return std::max(0, std::max(vox - node, node - vox - 1)); };
  // Pass x: marks (cx, cy, cz) -> g1 (nx, cy, cz).
  std::vector<int16_t> g1(static_cast<size_t>(nx) * cy * cz);
  RunIn(opts.num_threads, [&] {
    tbb::parallel_for(0, cz, [&](int z) {
      std::vector<int> right(nx);
      for (int y = 0; y < cy; ++y) {
        const uint8_t* m = &marks[(static_cast<size_t>(z) * cy + y) * cx];
        int16_t* out = &g1[(static_cast<size_t>(z) * cy + y) * nx];
        int next = std::numeric_limits<int>::max() / 2;  // nearest marked voxel >= i
        for (int i = nx - 1; i >= 0; --i) {
          if (i < cx && m[i]) next = i;
          right[i] = next;
        }
        int prev = std::numeric_limits<int>::min() / 2;  // nearest marked voxel <= i - 1
        for (int i = 0; i < nx; ++i) {
          if (i >= 1 && m[i - 1]) prev = i - 1;
          const int gi = std::min(right[i] - i, i - 1 - prev);
          out[i] = static_cast<int16_t>(gi >= W ? inf : gi * gi);
        }
      }
    });
  });
  marks.clear();
  marks.shrink_to_fit();
  // Pass y: g1 (nx, cy, cz) -> g2 (nx, ny, cz), values < 2 W^2 (each term <= W^2 in the window).
  std::vector<int16_t> g2(static_cast<size_t>(nx) * ny * cz);
  RunIn(opts.num_threads, [&] {
    tbb::parallel_for(0, cz, [&](int z) {
      for (int j = 0; j < ny; ++j) {
        int16_t* out = &g2[(static_cast<size_t>(z) * ny + j) * nx];
        std::fill(out, out + nx, static_cast<int16_t>(inf));
        for (int b = std::max(0, j - W); b <= std::min(cy - 1, j + W - 1); ++b) {
          const int gb = gap(j, b);
          const int16_t add = static_cast<int16_t>(gb * gb);
          const int16_t* in = &g1[(static_cast<size_t>(z) * cy + b) * nx];
          for (int i = 0; i < nx; ++i) out[i] = std::min(out[i], static_cast<int16_t>(in[i] + add));
        }
      }
    });
  });
  g1.clear();
  g1.shrink_to_fit();
  // Pass z: g2 (nx, ny, cz) -> squared gaps < 3 W^2 -> coarse codes (nx, ny, nz) via a table.
  std::vector<uint16_t> code_of(3 * inf + 1);
  for (int q = 0; q <= 3 * inf; ++q) {
    code_of[q] = Encode(q >= inf ? cband : std::min(cband, v_ * std::sqrt(static_cast<double>(q))), cband, coarse_step_);
  }
  coarse_codes_.assign(static_cast<size_t>(nx) * ny * nz, kMaxCode);
  RunIn(opts.num_threads, [&] {
    tbb::parallel_for(0, nz, [&](int l) {
      std::vector<int16_t> best(static_cast<size_t>(nx) * ny, static_cast<int16_t>(inf));
      for (int c = std::max(0, l - W); c <= std::min(cz - 1, l + W - 1); ++c) {
        const int gc = gap(l, c);
        const int16_t add = static_cast<int16_t>(gc * gc);
        const int16_t* in = &g2[static_cast<size_t>(c) * ny * nx];
        for (size_t q = 0; q < best.size(); ++q) best[q] = std::min(best[q], static_cast<int16_t>(in[q] + add));
      }
      uint16_t* out = &coarse_codes_[static_cast<size_t>(l) * ny * nx];
      for (size_t q = 0; q < best.size(); ++q) out[q] = code_of[best[q]];
    });
  });
}

namespace {

// max over the 8 corners c of a cell of (value(c) - |p - c|), value = code * step, for p at fractional
// position (fx, fy, fz) in [0, 1)^3 of a cell of edge `cell`; c points at corner (0, 0, 0) of a node
// array with strides 1, sy, sz. *saturated: some corner holds kMaxCode. Clamped at >= 0.
inline float CornerBound(const uint16_t* c, size_t sy, size_t sz, float fx, float fy, float fz, float cell,
                         float step, bool* saturated) {
#if defined(__SSE2__)
  // Lanes: (y, z) = (0,0), (1,0), (0,1), (1,1); the low 16 bits are the x = 0 corner, the high x = 1.
  uint32_t w[4];
  std::memcpy(&w[0], c, 4);
  std::memcpy(&w[1], c + sy, 4);
  std::memcpy(&w[2], c + sz, 4);
  std::memcpy(&w[3], c + sz + sy, 4);
  const __m128i pairs = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w));
  const __m128i lo = _mm_and_si128(pairs, _mm_set1_epi32(0xFFFF)), hi = _mm_srli_epi32(pairs, 16);
  const __m128i max_code = _mm_set1_epi32(kMaxCode);
  *saturated = _mm_movemask_epi8(_mm_or_si128(_mm_cmpeq_epi32(lo, max_code), _mm_cmpeq_epi32(hi, max_code))) != 0;
  const float y0 = fy * fy, y1 = (1 - fy) * (1 - fy), z0 = fz * fz, z1 = (1 - fz) * (1 - fz);
  const __m128 yz = _mm_set_ps(y1 + z1, y0 + z1, y1 + z0, y0 + z0);
  const __m128 r_lo = _mm_sqrt_ps(_mm_add_ps(yz, _mm_set1_ps(fx * fx)));
  const __m128 r_hi = _mm_sqrt_ps(_mm_add_ps(yz, _mm_set1_ps((1 - fx) * (1 - fx))));
  const __m128 vstep = _mm_set1_ps(step), vcell = _mm_set1_ps(cell);
  const __m128 b_lo = _mm_sub_ps(_mm_mul_ps(_mm_cvtepi32_ps(lo), vstep), _mm_mul_ps(vcell, r_lo));
  const __m128 b_hi = _mm_sub_ps(_mm_mul_ps(_mm_cvtepi32_ps(hi), vstep), _mm_mul_ps(vcell, r_hi));
  __m128 m = _mm_max_ps(b_lo, b_hi);
  m = _mm_max_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_max_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
  return std::max(0.0f, _mm_cvtss_f32(m));
#else
  float best = 0.0f;
  bool sat = false;
  for (int k = 0; k < 8; ++k) {
    const int dx = k & 1, dy = (k >> 1) & 1, dz = k >> 2;
    const uint16_t code = c[dx + dy * sy + dz * sz];
    const float ex = fx - dx, ey = fy - dy, ez = fz - dz;
    best = std::max(best, code * step - cell * std::sqrt(ex * ex + ey * ey + ez * ez));
    sat = sat || code == kMaxCode;
  }
  *saturated = sat;
  return best;
#endif
}

}  // namespace

float DistanceBoundGrid::LowerBound(const Vec3& p_O) const {
  float fine;
  if (FineBound(p_O, &fine)) return fine;
  return std::max(fine, FarBound(p_O));
}

bool DistanceBoundGrid::IsFartherThan(const Vec3& p_O, float distance) const {
  float fine;
  const bool final = FineBound(p_O, &fine);
  if (fine > distance) return true;
  if (final) return false;
  return FarBound(p_O) > distance;
}

bool DistanceBoundGrid::FineBound(const Vec3& p_O, float* bound) const {
  const double ux = (p_O.x() - fine_origin_.x()) * inv_h_;
  const double uy = (p_O.y() - fine_origin_.y()) * inv_h_;
  const double uz = (p_O.z() - fine_origin_.z()) * inv_h_;
  // Negated comparisons so that NaN goes to the far-field path (which returns 0 for it).
  if (!(ux >= 0 && uy >= 0 && uz >= 0 && ux < fine_cells_.x() && uy < fine_cells_.y() && uz < fine_cells_.z())) {
    *bound = 0.0f;
    return false;
  }
  const unsigned ix = static_cast<unsigned>(ux), iy = static_cast<unsigned>(uy), iz = static_cast<unsigned>(uz);
  const int32_t slot =
      block_table_[(static_cast<size_t>(iz / kBlock) * static_cast<unsigned>(fine_blocks_.y()) + iy / kBlock) *
                       static_cast<unsigned>(fine_blocks_.x()) +
                   ix / kBlock];
  if (slot == kNoBlock) {
    *bound = fine_floor_;
    return false;
  }
  const uint16_t* c = &fine_block_codes_[static_cast<size_t>(slot) * kBlockNodes +
                                         ((iz % kBlock) * kBlockSide + iy % kBlock) * kBlockSide + ix % kBlock];
  bool saturated;
  *bound = CornerBound(c, kBlockSide, kBlockSide * kBlockSide, static_cast<float>(ux - ix), static_cast<float>(uy - iy),
                       static_cast<float>(uz - iz), static_cast<float>(h_), fine_step_, &saturated);
  // All corners within the band: the fine bound is the tight one. Else the far field may do better.
  return !saturated;
}

float DistanceBoundGrid::FarBound(const Vec3& p_O) const {
  const double ux = (p_O.x() - coarse_origin_.x()) * inv_v_;
  const double uy = (p_O.y() - coarse_origin_.y()) * inv_v_;
  const double uz = (p_O.z() - coarse_origin_.z()) * inv_v_;
  if (!(ux >= 0 && uy >= 0 && uz >= 0 && ux < coarse_nodes_.x() - 1 && uy < coarse_nodes_.y() - 1 &&
        uz < coarse_nodes_.z() - 1)) {
    return BoxBound(p_O);  // outside the coarse grid: the box distance (>= coarse_band there)
  }
  const unsigned ix = static_cast<unsigned>(ux), iy = static_cast<unsigned>(uy), iz = static_cast<unsigned>(uz);
  const size_t sy = static_cast<size_t>(coarse_nodes_.x()), sz = sy * coarse_nodes_.y();
  bool saturated;
  const float coarse = CornerBound(&coarse_codes_[iz * sz + iy * sy + ix], sy, sz, static_cast<float>(ux - ix),
                                   static_cast<float>(uy - iy), static_cast<float>(uz - iz), static_cast<float>(v_),
                                   coarse_step_, &saturated);
  // The box distance is cheap and beats the coarse bound near flat box-like faces and beyond the band.
  return std::max(coarse, BoxBound(p_O));
}

float DistanceBoundGrid::BoxBound(const Vec3& p_O) const {
  const double d2 = BoxDistanceSquared(p_O, bounds_.min(), bounds_.max());
  if (!(d2 > 0)) return 0.0f;  // inside, or NaN
  return FloatDown(std::sqrt(d2));
}

double DistanceBoundGrid::WorstCaseSlackNearSurface() const { return std::sqrt(3.0) * h_ + kStoreMargin; }

size_t DistanceBoundGrid::MemoryBytes() const {
  return sizeof(*this) + block_table_.capacity() * sizeof(int32_t) + fine_block_codes_.capacity() * sizeof(uint16_t) +
         coarse_codes_.capacity() * sizeof(uint16_t);
}

float DistanceBoundGrid::FineNodeValue(const Eigen::Vector3i& ijk) const {
  const Eigen::Vector3i n = FineNodeCount();
  BIGRASP_CHECK((ijk.array() >= 0).all() && (ijk.array() < n.array()).all(), "fine node ", ijk.transpose(),
                " outside ", n.transpose());
  // A node on the far face of the lattice belongs to the block below it.
  Eigen::Vector3i b, l;
  for (int k = 0; k < 3; ++k) {
    b[k] = std::min(ijk[k] / kBlock, fine_blocks_[k] - 1);
    l[k] = ijk[k] - b[k] * kBlock;
  }
  const int32_t slot = block_table_[(static_cast<size_t>(b.z()) * fine_blocks_.y() + b.y()) * fine_blocks_.x() + b.x()];
  if (slot == kNoBlock) return static_cast<float>(kMaxCode) * fine_step_;
  const uint16_t code =
      fine_block_codes_[static_cast<size_t>(slot) * kBlockNodes + (l.z() * kBlockSide + l.y()) * kBlockSide + l.x()];
  return static_cast<float>(code) * fine_step_;
}

}  // namespace bigrasp
