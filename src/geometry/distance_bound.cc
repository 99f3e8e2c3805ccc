#include "geometry/distance_bound.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace bigrasp {
namespace {

// Margin subtracted from every stored distance so that float rounding (of the stored value, of the
// query's corner distances) never lifts the bound above the truth. Rounding errors are ~1e-9 m for
// objects of a few metres; 1e-6 m is far above them and far below any geometric tolerance.
constexpr double kStoreMargin = 1e-6;
constexpr uint16_t kMaxCode = 65535;
constexpr uint16_t kInfGap = 65535;

struct Tri {
  Vec3 a, b, c;
  Vec3 n;     // (b - a) x (c - a)
  double nn;  // n . n; 0 for a degenerate triangle
  Vec3 lo, hi;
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
// true distance, so a misclassification by rounding cannot overestimate. A degenerate triangle (zero
// normal) falls back to its three edges.
double PointTriangleDistanceSquared(const Vec3& p, const Tri& t) {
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
  if (!(t.nn > 0)) {
    return std::min({SegmentDistanceSquared(p, t.a, t.b), SegmentDistanceSquared(p, t.b, t.c),
                     SegmentDistanceSquared(p, t.c, t.a)});
  }
  const double s = t.n.dot(ap);
  return s * s / t.nn;
}

double BoxDistanceSquared(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const Vec3 gap = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return gap.squaredNorm();
}

// Largest float <= x (x >= 0).
float FloatDown(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, 0.0f);
  return f;
}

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

double Mb(double bytes) { return bytes / (1024.0 * 1024.0); }

}  // namespace

DistanceBoundGrid::DistanceBoundGrid(const TriangleMesh& mesh_O, const DistanceBoundOptions& opts) : opts_(opts) {
  const std::string what = "distance bound grid for '" + mesh_O.source + "'";
  if (mesh_O.NumTriangles() == 0) Fail(what, ": 0 triangles; expected a non-empty triangle mesh");
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(opts.fine_cell) || !positive(opts.fine_band) || opts.fine_band < opts.fine_cell) {
    Fail(what, ": fine_cell ", opts.fine_cell, " m and fine_band ", opts.fine_band,
         " m; expected 0 < fine_cell <= fine_band");
  }
  if (!positive(opts.coarse_cell) || !positive(opts.coarse_band) || opts.coarse_band < opts.coarse_cell) {
    Fail(what, ": coarse_cell ", opts.coarse_cell, " m and coarse_band ", opts.coarse_band,
         " m; expected 0 < coarse_cell <= coarse_band");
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
  if (!(fixed_bytes <= static_cast<double>(opts.max_bytes))) {
    Fail(what, ": grids for a ", ext.x(), " x ", ext.y(), " x ", ext.z(), " m mesh need more than ",
         Mb(fixed_bytes), " MB (limit ", Mb(static_cast<double>(opts.max_bytes)),
         " MB); raise fine_cell/coarse_cell or max_bytes");
  }
  fine_blocks_ = fine_blocks_d.cast<int>();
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
    std::vector<std::vector<uint64_t>> chunk_pairs(num_chunks);
    tbb::parallel_for(0, num_chunks, [&](int ch) {
      std::vector<uint64_t>& out = chunk_pairs[ch];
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
              if (PointTriangleDistanceSquared(centre, t) > block_reach * block_reach * (1 + 1e-9)) continue;
              const uint64_t id = (static_cast<uint64_t>(z) * nby + y) * nbx + x;
              out.push_back((id << 32) | static_cast<uint64_t>(ti));
            }
          }
        }
      }
    });
    std::vector<uint64_t> pairs;
    for (auto& c : chunk_pairs) pairs.insert(pairs.end(), c.begin(), c.end());
    chunk_pairs.clear();
    std::sort(pairs.begin(), pairs.end());
    // Unique blocks (the build's own 8^3-node blocks, no shared layer).
    std::vector<int32_t> unique_table(num_blocks, kNoBlock);
    std::vector<uint32_t> unique_ids;
    std::vector<size_t> unique_begin;
    for (size_t i = 0; i < pairs.size(); ++i) {
      const uint32_t id = static_cast<uint32_t>(pairs[i] >> 32);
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
          const Tri& t = tris[static_cast<uint32_t>(pairs[pi])];
          Eigen::Vector3i i0, i1;
          for (int k = 0; k < 3; ++k) {
            i0[k] = std::max(base[k], static_cast<int>(std::ceil((t.lo[k] - reach - fine_origin_[k]) * inv_h_)));
            i1[k] = std::min(base[k] + kBlock - 1,
                             static_cast<int>(std::floor((t.hi[k] + reach - fine_origin_[k]) * inv_h_)));
          }
          for (int z = i0.z(); z <= i1.z(); ++z) {
            const double pz = fine_origin_.z() + z * h_;
            const double gz = std::max({t.lo.z() - pz, pz - t.hi.z(), 0.0});
            for (int y = i0.y(); y <= i1.y(); ++y) {
              const double py = fine_origin_.y() + y * h_;
              const double gy = std::max({t.lo.y() - py, py - t.hi.y(), 0.0});
              const double gyz = gy * gy + gz * gz;
              float* row = d2 + ((z - base.z()) * kBlock + (y - base.y())) * kBlock - base.x();
              for (int x = i0.x(); x <= i1.x(); ++x) {
                const double px = fine_origin_.x() + x * h_;
                const double gx = std::max({t.lo.x() - px, px - t.hi.x(), 0.0});
                // The distance to the triangle's box is a lower bound: skip when it cannot improve.
                if (static_cast<float>(gx * gx + gyz) >= row[x]) continue;
                const float e = static_cast<float>(PointTriangleDistanceSquared(Vec3(px, py, pz), t));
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
    auto unique_distance = [&](int gx, int gy, int gz) -> double {
      const int bx = gx / kBlock, by = gy / kBlock, bz = gz / kBlock;
      if (bx >= nbx || by >= nby || bz >= nbz) return band;
      const int32_t s = unique_table[(static_cast<size_t>(bz) * nby + by) * nbx + bx];
      if (s == kNoBlock) return band;
      const float e = unique_d2[static_cast<size_t>(s) * kUniqueNodes +
                                ((gz - bz * kBlock) * kBlock + (gy - by * kBlock)) * kBlock + (gx - bx * kBlock)];
      if (e >= band2) return band;  // untouched node: no triangle within the band
      return std::min(band, std::sqrt(static_cast<double>(e)));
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
        bool any = false;
        for (int z = 0; z < kBlockSide; ++z) {
          for (int y = 0; y < kBlockSide; ++y) {
            for (int x = 0; x < kBlockSide; ++x) {
              const uint16_t code = Encode(unique_distance(x0 + x, y0 + y, z0 + z), band, fine_step_);
              out[(z * kBlockSide + y) * kBlockSide + x] = code;
              any = any || code < kMaxCode;
            }
          }
        }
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

  // ---- Coarse: mark the voxels (coarse cells) whose circumscribed sphere a triangle touches; every
  // surface point lies in a marked voxel, so the distance to the nearest marked voxel box is a lower
  // bound of the distance to the surface.
  const int cx = nc.x(), cy = nc.y(), cz = nc.z();
  const int nx = cx + 1, ny = cy + 1, nz = cz + 1;
  std::vector<uint8_t> marks(static_cast<size_t>(cx) * cy * cz, 0);
  const double vr = 0.5 * std::sqrt(3.0) * v_;
  for (const Tri& t : tris) {
    Eigen::Vector3i v0, v1;
    for (int k = 0; k < 3; ++k) {
      v0[k] = std::max(0, static_cast<int>(std::floor((t.lo[k] - vr - coarse_origin_[k]) * inv_v_)));
      v1[k] = std::min(nc[k] - 1, static_cast<int>(std::floor((t.hi[k] + vr - coarse_origin_[k]) * inv_v_)));
    }
    for (int z = v0.z(); z <= v1.z(); ++z) {
      for (int y = v0.y(); y <= v1.y(); ++y) {
        for (int x = v0.x(); x <= v1.x(); ++x) {
          uint8_t& m = marks[(static_cast<size_t>(z) * cy + y) * cx + x];
          if (m) continue;
          const Vec3 centre = coarse_origin_ + (Vec3(x, y, z).array() + 0.5).matrix() * v_;
          if (PointTriangleDistanceSquared(centre, t) <= vr * vr * (1 + 1e-9)) m = 1;
        }
      }
    }
  }
  // Separable exact distance (in voxel units, squared, integer) from each node to the nearest marked
  // voxel box: the per-axis gap between node i and voxel a (spanning nodes a..a+1) is
  // max(0, a - i, i - a - 1). Gaps beyond the band window W saturate.
  const int W = static_cast<int>(std::ceil(cband * inv_v_)) + 1;
  const int inf = W * W;  // any squared gap >= W^2 means >= band
  auto gap = [](int node, int vox) { return std::max({0, vox - node, node - vox - 1}); };
  // Pass x: marks (cx, cy, cz) -> g1 (nx, cy, cz).
  std::vector<uint16_t> g1(static_cast<size_t>(nx) * cy * cz);
  RunIn(opts.num_threads, [&] {
    tbb::parallel_for(0, cz, [&](int z) {
      std::vector<int> right(nx);
      for (int y = 0; y < cy; ++y) {
        const uint8_t* m = &marks[(static_cast<size_t>(z) * cy + y) * cx];
        uint16_t* out = &g1[(static_cast<size_t>(z) * cy + y) * nx];
        int next = std::numeric_limits<int>::max() / 2;  // nearest marked voxel >= i
        for (int i = nx - 1; i >= 0; --i) {
          if (i < cx && m[i]) next = i;
          right[i] = next;
        }
        int prev = std::numeric_limits<int>::min() / 2;  // nearest marked voxel <= i - 1
        for (int i = 0; i < nx; ++i) {
          if (i >= 1 && m[i - 1]) prev = i - 1;
          const int gi = std::min(right[i] - i, i - 1 - prev);
          out[i] = static_cast<uint16_t>(gi >= W ? inf : gi * gi);
        }
      }
    });
  });
  marks.clear();
  marks.shrink_to_fit();
  // Pass y: g1 (nx, cy, cz) -> g2 (nx, ny, cz).
  std::vector<uint16_t> g2(static_cast<size_t>(nx) * ny * cz);
  RunIn(opts.num_threads, [&] {
    tbb::parallel_for(0, cz, [&](int z) {
      for (int j = 0; j < ny; ++j) {
        uint16_t* out = &g2[(static_cast<size_t>(z) * ny + j) * nx];
        std::fill(out, out + nx, static_cast<uint16_t>(inf));
        for (int b = std::max(0, j - W); b <= std::min(cy - 1, j + W - 1); ++b) {
          const int gb = gap(j, b);
          const int add = gb * gb;
          const uint16_t* in = &g1[(static_cast<size_t>(z) * cy + b) * nx];
          for (int i = 0; i < nx; ++i) {
            const int s = std::min(inf, in[i] + add);
            if (s < out[i]) out[i] = static_cast<uint16_t>(s);
          }
        }
      }
    });
  });
  g1.clear();
  g1.shrink_to_fit();
  // Pass z: g2 (nx, ny, cz) -> coarse codes (nx, ny, nz).
  coarse_codes_.assign(static_cast<size_t>(nx) * ny * nz, kMaxCode);
  RunIn(opts.num_threads, [&] {
    tbb::parallel_for(0, nz, [&](int l) {
      std::vector<int> best(static_cast<size_t>(nx) * ny, inf);
      for (int c = std::max(0, l - W); c <= std::min(cz - 1, l + W - 1); ++c) {
        const int gc = gap(l, c);
        const int add = gc * gc;
        const uint16_t* in = &g2[static_cast<size_t>(c) * ny * nx];
        for (size_t q = 0; q < best.size(); ++q) best[q] = std::min(best[q], in[q] + add);
      }
      uint16_t* out = &coarse_codes_[static_cast<size_t>(l) * ny * nx];
      for (size_t q = 0; q < best.size(); ++q) {
        const double d = best[q] >= inf ? cband : std::min(cband, v_ * std::sqrt(static_cast<double>(best[q])));
        out[q] = Encode(d, cband, coarse_step_);
      }
    });
  });
}

float DistanceBoundGrid::LowerBound(const Vec3& p_O) const {
  const double ux = (p_O.x() - fine_origin_.x()) * inv_h_;
  const double uy = (p_O.y() - fine_origin_.y()) * inv_h_;
  const double uz = (p_O.z() - fine_origin_.z()) * inv_h_;
  // Negated comparisons so that NaN goes to the slow path.
  if (!(ux >= 0 && uy >= 0 && uz >= 0 && ux < fine_blocks_.x() * kBlock && uy < fine_blocks_.y() * kBlock &&
        uz < fine_blocks_.z() * kBlock)) {
    return SlowPath(p_O, 0.0f);
  }
  const int ix = static_cast<int>(ux), iy = static_cast<int>(uy), iz = static_cast<int>(uz);
  const int32_t slot =
      block_table_[(static_cast<size_t>(iz / kBlock) * fine_blocks_.y() + iy / kBlock) * fine_blocks_.x() +
                   ix / kBlock];
  if (slot == kNoBlock) return SlowPath(p_O, fine_floor_);
  const float fx = static_cast<float>(ux - ix), fy = static_cast<float>(uy - iy), fz = static_cast<float>(uz - iz);
  const uint16_t* c = &fine_block_codes_[static_cast<size_t>(slot) * kBlockNodes +
                                         ((iz % kBlock) * kBlockSide + iy % kBlock) * kBlockSide + ix % kBlock];
  constexpr int kS = kBlockSide, kS2 = kBlockSide * kBlockSide;
  const float h = static_cast<float>(h_);
  const float x0 = fx * fx, x1 = (1 - fx) * (1 - fx), y0 = fy * fy, y1 = (1 - fy) * (1 - fy);
  const float z0 = fz * fz, z1 = (1 - fz) * (1 - fz);
  const uint16_t code[8] = {c[0], c[1], c[kS], c[kS + 1], c[kS2], c[kS2 + 1], c[kS2 + kS], c[kS2 + kS + 1]};
  const float r2[8] = {x0 + y0 + z0, x1 + y0 + z0, x0 + y1 + z0, x1 + y1 + z0,
                       x0 + y0 + z1, x1 + y0 + z1, x0 + y1 + z1, x1 + y1 + z1};
  float best = 0.0f;
  int max_code = 0;
  for (int k = 0; k < 8; ++k) {
    best = std::max(best, static_cast<float>(code[k]) * fine_step_ - h * std::sqrt(r2[k]));
    max_code = std::max(max_code, static_cast<int>(code[k]));
  }
  if (max_code < kMaxCode) return best;  // all corners within the band: the fine bound is the tight one
  return SlowPath(p_O, best);
}

float DistanceBoundGrid::SlowPath(const Vec3& p_O, float fine_bound) const {
  return std::max({fine_bound, CoarseBound(p_O), BoxBound(p_O)});
}

float DistanceBoundGrid::CoarseBound(const Vec3& p_O) const {
  const double ux = (p_O.x() - coarse_origin_.x()) * inv_v_;
  const double uy = (p_O.y() - coarse_origin_.y()) * inv_v_;
  const double uz = (p_O.z() - coarse_origin_.z()) * inv_v_;
  if (!(ux >= 0 && uy >= 0 && uz >= 0 && ux < coarse_nodes_.x() - 1 && uy < coarse_nodes_.y() - 1 &&
        uz < coarse_nodes_.z() - 1)) {
    return 0.0f;
  }
  const int ix = static_cast<int>(ux), iy = static_cast<int>(uy), iz = static_cast<int>(uz);
  const int sx = 1, sy = coarse_nodes_.x(), sz = coarse_nodes_.x() * coarse_nodes_.y();
  const uint16_t* c = &coarse_codes_[static_cast<size_t>(iz) * sz + static_cast<size_t>(iy) * sy + ix];
  const float fx = static_cast<float>(ux - ix), fy = static_cast<float>(uy - iy), fz = static_cast<float>(uz - iz);
  const float v = static_cast<float>(v_);
  const float x0 = fx * fx, x1 = (1 - fx) * (1 - fx), y0 = fy * fy, y1 = (1 - fy) * (1 - fy);
  const float z0 = fz * fz, z1 = (1 - fz) * (1 - fz);
  const uint16_t code[8] = {c[0],      c[sx],      c[sy],      c[sy + sx],
                            c[sz],     c[sz + sx], c[sz + sy], c[sz + sy + sx]};
  const float r2[8] = {x0 + y0 + z0, x1 + y0 + z0, x0 + y1 + z0, x1 + y1 + z0,
                       x0 + y0 + z1, x1 + y0 + z1, x0 + y1 + z1, x1 + y1 + z1};
  float best = 0.0f;
  for (int k = 0; k < 8; ++k) best = std::max(best, static_cast<float>(code[k]) * coarse_step_ - v * std::sqrt(r2[k]));
  return best;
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
