// A rigorous, cheap lower bound of the unsigned distance from a point to a triangle mesh, for culling
// (e.g. hand-closing rays: a sample of radius r moving at most D cannot touch the object if
// LowerBound(centre) > r + D). See docs/distance_bound.md for the construction and measured figures.
//
// Two node lattices over the mesh frame O (metres):
//  - fine: cell h (default 2 mm), sparse blocks of 8^3 cells; every node whose distance to the mesh is
//    below the band B (default 1 cm) stores the EXACT unsigned point-triangle distance (minus 1e-6 m and
//    rounded down to a 16-bit step of ~B/65535 ~ 0.15 um); farther nodes store a code meaning ">= B"
//    (read as B - 1e-6). Blocks whose nodes are all >= B are not stored.
//  - coarse (far field): dense, cell v (default 1 cm), band Bc (default 8 cm). A node stores the distance
//    to the nearest "surface voxel" (a v-cell that a triangle overlaps; every surface point lies in
//    one), which is <= the true distance, capped at Bc.
// A query takes the fine cell's 8 corners c and returns max_c (value(c) - |p - c|) (the distance is
// 1-Lipschitz), combined with the coarse cell's bound and the distance to the mesh's bounding box.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/types.h"
#include "geometry/mesh.h"

namespace bigrasp {

struct DistanceBoundOptions {
  double fine_cell = 0.002;    // h, metres, > 0
  double fine_band = 0.01;     // B, metres, >= fine_cell: exact node distances are kept below B
  double coarse_cell = 0.01;   // v, metres, > 0
  double coarse_band = 0.08;   // Bc, metres, in [coarse_cell, 100 coarse_cell]: coarse bounds are capped at Bc
  /// Memory cap for the stored grids and the build's temporaries (bytes). A mesh that would need more
  /// is refused with bigrasp::Error (never coarsened silently): raise fine_cell or this cap.
  size_t max_bytes = size_t{256} << 20;
  /// Threads for the build: 0 = TBB's default. The result is bit-identical for every thread count.
  int num_threads = 0;
};

/// Immutable after construction; LowerBound is thread-safe (const, no mutable state) and allocation-free.
class DistanceBoundGrid {
 public:
  /// Builds both grids for mesh_O (vertices in frame O, metres), in parallel (TBB), with a result
  /// independent of the thread count. Zero-area triangles and slivers (sine of an angle <= 1e-8) count
  /// by their three edges. Open, non-manifold and multi-part meshes are fine (unsigned distance).
  /// Throws bigrasp::Error, one line naming mesh_O.source, for: 0 triangles, a vertex index out of
  /// range, a non-finite vertex, bad options (non-positive or non-finite sizes, band < cell,
  /// coarse_band > 100 coarse_cell), grids that would exceed opts.max_bytes (never coarsens silently).
  explicit DistanceBoundGrid(const TriangleMesh& mesh_O, const DistanceBoundOptions& opts = {});

  /// L with 0 <= L <= (true unsigned distance from p_O to the mesh surface), for every finite p_O in
  /// frame O (metres), also outside the grids (there: the distance to the mesh's bounding box).
  /// Non-finite p_O returns 0. Tightness (tested): where the true distance d <= B - h*sqrt(3)/2,
  /// d - L <= h*sqrt(3) (worst case; ~0.37 h near flat faces, WorstCaseSlackNearSurface()); between B
  /// and Bc the bound comes from the coarse grid (slack <= 2 v sqrt(3) worst case, <= 2.1 cm measured); beyond
  /// the coarse band L saturates at about Bc - v sqrt(3)/2, beyond the coarse grid it is the box distance.
  float LowerBound(const Vec3& p_O) const;

  /// Same as LowerBound(p_O) > distance (true only if the true distance > distance), cheaper when the
  /// fine grid alone decides (e.g. a point in an unstored fine block and distance < B - h sqrt(3)/2).
  bool IsFartherThan(const Vec3& p_O, float distance) const;

  /// Documented worst-case slack d - L for points with d <= B - h sqrt(3)/2: h sqrt(3) (+ 1e-6 m margin).
  double WorstCaseSlackNearSurface() const;

  /// Bytes held by the grids (block table, fine blocks, coarse grid).
  size_t MemoryBytes() const;
  int NumFineBlocks() const { return static_cast<int>(fine_block_codes_.size() / kBlockNodes); }
  const DistanceBoundOptions& options() const { return opts_; }
  const Eigen::AlignedBox3d& mesh_bounds() const { return bounds_; }

  /// Test access to the fine lattice: node (i, j, k) is at FineNodePosition({i, j, k}); valid indices
  /// are 0 <= index < FineNodeCount() per axis. FineNodeValue is the stored value (metres): exact
  /// distance - 1e-6 rounded down to the 16-bit step, or B for ">= B".
  Eigen::Vector3i FineNodeCount() const { return (fine_blocks_ * kBlock).array() + 1; }
  Vec3 FineNodePosition(const Eigen::Vector3i& ijk) const { return fine_origin_ + ijk.cast<double>() * h_; }
  float FineNodeValue(const Eigen::Vector3i& ijk) const;

 private:
  static constexpr int kBlock = 8;                 // cells per block edge
  static constexpr int kBlockSide = kBlock + 1;    // stored nodes per block edge (shared face layer)
  static constexpr int kBlockNodes = kBlockSide * kBlockSide * kBlockSide;
  static constexpr int kNoBlock = -1;

  // Fine-grid bound in *bound; true when it is final (all 8 corners within the band), else the far
  // field (FarBound: coarse grid or box distance) may be larger.
  bool FineBound(const Vec3& p_O, float* bound) const;
  float FarBound(const Vec3& p_O) const;
  float BoxBound(const Vec3& p_O) const;

  DistanceBoundOptions opts_;
  Eigen::AlignedBox3d bounds_;
  double h_ = 0, inv_h_ = 0;
  float fine_step_ = 0;        // metres per code unit (B / 65535)
  float fine_floor_ = 0;       // B - h sqrt(3)/2: bound inside a fine cell whose block is not stored
  Vec3 fine_origin_;
  Eigen::Vector3i fine_blocks_ = Eigen::Vector3i::Zero();  // block lattice dimensions
  Eigen::Vector3d fine_cells_ = Eigen::Vector3d::Zero();   // kBlock * fine_blocks_, for range tests
  std::vector<int32_t> block_table_;       // dense over fine_blocks_: slot or kNoBlock
  std::vector<uint16_t> fine_block_codes_; // kBlockNodes per slot, x fastest
  double v_ = 0, inv_v_ = 0;
  float coarse_step_ = 0;      // Bc / 65535
  Vec3 coarse_origin_;
  Eigen::Vector3i coarse_nodes_ = Eigen::Vector3i::Zero();
  std::vector<uint16_t> coarse_codes_;     // dense, x fastest
};

}  // namespace bigrasp
