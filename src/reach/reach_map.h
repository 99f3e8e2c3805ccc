// ReachMap: a sparse 6D reachability map over the pose X_AB of a chain's tip frame B in its root
// frame A (paper Sec. II-A). The map knows nothing about robots: it is filled from a pose sampler
// callback (src/reach/robot_maps.h wires it to a robot's chains).
//
// Cells: a 3D position grid (axis-aligned box [lower, upper) in frame A, cubic cells of edge
// cell_size metres) times an SO3Grid over the orientation R_AB (4 n^3 near-uniform cells, see
// so3_grid.h). Each cell holds how many samples landed in it; only non-zero cells are stored.
// Cell key: ((ix * ny + iy) * nz + iz) * num_orientation_cells + orientation_cell.
//
// Building is thread-pooled (TBB) and deterministic: samples are grouped in fixed blocks of
// kBuildBlock samples, block b draws from Rng::ForStream(seed, b), and per-thread partial maps are
// merged by adding counts, so the same (grid, sampler, seed, samples) gives the same map (and a
// byte-identical file) for any thread count.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/rng.h"
#include "core/types.h"
#include "reach/compact_count_table.h"
#include "reach/count_table.h"
#include "reach/so3_grid.h"

namespace bigrasp {

/// Largest number of position cells along one axis of a map (2^16: 655 m at 1 cm cells).
constexpr double kReachMaxCellsPerAxis = 65536;
/// Largest planar cut ReachMap::Slice returns (2^24 cells, 128 MiB of doubles).
constexpr uint64_t kReachMaxSliceCells = uint64_t{1} << 24;

/// Resolution and bounds of a map. Positions are in frame A, metres.
struct ReachGrid {
  Vec3 lower = Vec3::Constant(-1.0);  ///< Box corner (m).
  Vec3 upper = Vec3::Constant(1.0);   ///< Opposite corner (m); upper > lower on every axis.
  double cell_size = 0.05;            ///< Position cell edge (m), > 0.
  int orientation_divisions = 8;      ///< SO3Grid divisions n (4 n^3 orientation cells).

  /// Cells per axis: ceil((upper - lower) / cell_size) (the box is extended to whole cells).
  std::array<int, 3> dims() const;
  /// Throws Error "<what>: ..." naming the bad field if the grid is unusable (non-finite or
  /// inverted bounds, cell_size <= 0, more than kReachMaxCellsPerAxis cells along an axis, more than
  /// 2^62 cells, divisions out of 1..256).
  void Validate(const std::string& what) const;
};

/// Provenance and identity of a map, stored in the file header.
struct ReachMapInfo {
  std::string robot;           ///< Robot name (informative).
  std::string profile_sha256;  ///< Hash identifying the robot profile (checked on load).
  std::string chain;           ///< Chain label, e.g. "arms" or "base" (checked on load).
  std::string frame_a, frame_b;  ///< Names of the root / tip frames, e.g. "L", "R".
  uint64_t seed = 0;
  uint64_t samples = 0;         ///< Samples drawn (including rejected and out-of-bounds ones).
  uint64_t accepted = 0;        ///< Samples that were counted into a cell.
  uint64_t rejected = 0;        ///< Samples the sampler rejected (e.g. self-collision).
  uint64_t out_of_bounds = 0;   ///< Accepted samples whose position was outside the grid box.
  std::string software;         ///< bigrasp version + git SHA that built the map.
};

/// Draws one sample: fills *X_AB and returns true, or returns false to reject the sample (e.g. a
/// self-colliding configuration). Must draw all its random numbers from `rng`.
using PoseSampler = std::function<bool(Rng& rng, Pose* X_AB)>;
/// Creates one sampler per worker thread (so samplers may own scratch space). Called concurrently.
using PoseSamplerFactory = std::function<PoseSampler()>;
/// Draws n samples in order: the same random numbers in the same order as n calls of a
/// PoseSampler, with ok[i] its result and X_AB[i] its pose (batched samplers vectorise the FK).
using PoseBatchSampler = std::function<void(Rng& rng, int n, Pose* X_AB, bool* ok)>;
using PoseBatchSamplerFactory = std::function<PoseBatchSampler()>;

struct ReachBuildOptions {
  uint64_t samples = 1000000;  ///< Total samples to draw.
  uint64_t seed = 1;
  int threads = 0;             ///< Worker threads; 0 = all hardware threads.
  /// Optional progress report (samples done, total); called from one worker at a time, at most
  /// every ~0.5 s, and once at the end.
  std::function<void(uint64_t done, uint64_t total)> progress;
  /// How samples are counted into cells. false (default, for grids whose keys fit 32 bits): each
  /// worker appends the 32-bit cell keys to one of ~2048 key-range buckets, and the buckets are
  /// sorted and run-length counted at the end (in parallel), then put into the compact table; no
  /// 1-GiB hash table per worker, no merge of tables. true: the per-worker CountTables merged at
  /// the end (the plain reference the tests compare against; also what grids of 2^32 - 1 or more
  /// cells use). Both give the same cells.
  bool hash_tables = false;
  /// Bucketed counting: raw keys a worker keeps before it counts its buckets (memory bound: 4 bytes
  /// per key). The default is 16 Mi (64 MiB); tests set a small value to exercise the early counts.
  size_t raw_keys_per_worker = size_t{16} << 20;
};

/// How a pose is judged reachable (Algorithm 1 line 3: recall matters more than precision).
struct ReachQuery {
  uint32_t min_count = 1;   ///< A cell counts as reachable with at least this many samples.
  bool neighbours = true;   ///< Also accept if a neighbouring cell is reachable (see CountNear).
};

/// A planar cut through the position grid; values(iu, iv) for the cell centred at
/// (u0 + (iu + 0.5) * cell, v0 + (iv + 0.5) * cell) along axes (axis_u, axis_v).
struct ReachSlice {
  int axis_normal = 2, axis_u = 0, axis_v = 1;  ///< 0 = x, 1 = y, 2 = z (of frame A).
  double coordinate = 0.0;                      ///< Cut position along axis_normal (m).
  double u0 = 0.0, v0 = 0.0, cell = 0.0;
  MatX values;
};

class ReachMap {
 public:
  /// Samples per RNG block (fixed: determinism does not depend on it changing with threads).
  static constexpr uint64_t kBuildBlock = 4096;
  /// Key returned by CellKey for a pose outside the grid.
  static constexpr uint64_t kOutside = CountTable::kEmpty;

  /// An empty map. Throws Error if the grid is invalid.
  ReachMap(const ReachGrid& grid, ReachMapInfo info);

  /// Builds a map by drawing options.samples poses from per-thread samplers (see file comment).
  /// info.seed / samples / accepted / rejected / out_of_bounds are filled in.
  static ReachMap Build(const ReachGrid& grid, ReachMapInfo info,
                        const PoseSamplerFactory& sampler_factory,
                        const ReachBuildOptions& options);
  /// The same with batched samplers (the same map as the PoseSampler they batch).
  static ReachMap Build(const ReachGrid& grid, ReachMapInfo info,
                        const PoseBatchSamplerFactory& sampler_factory,
                        const ReachBuildOptions& options);

  const ReachGrid& grid() const { return grid_; }
  const ReachMapInfo& info() const { return info_; }
  ReachMapInfo& mutable_info() { return info_; }
  const So3Grid& so3() const { return so3_; }
  /// Number of cells with a non-zero count.
  size_t num_cells() const { return compact_ ? cells_.size() : table_.size(); }
  /// Total number of cells of the grid (reached or not).
  uint64_t total_cells() const { return total_cells_; }
  /// The largest count of any cell (0 for an empty map).
  uint32_t max_count() const { return max_count_; }
  /// Bytes of memory used by the cell tables.
  size_t memory_bytes() const {
    return (compact_ ? cells_.memory_bytes() : table_.memory_bytes()) + free_xy_.memory_bytes() +
           (reached_positions_.capacity() + orientation_groups_.capacity()) * sizeof(uint64_t);
  }
  /// True once the cells are in the 6-byte-slot CompactCountTable (after Build, Load or Merge,
  /// for grids of fewer than 2^32 - 1 cells); AddPose turns it back into a CountTable.
  bool compact() const { return compact_; }
  /// Moves the cells into the compact table (on, if the grid's keys fit it) or into a CountTable
  /// (off): same content and answers, for the tests and benchmarks that compare the two.
  void UseCompactCells(bool on);

  /// The cell of a pose X_AB, or kOutside if its position is outside the grid box.
  uint64_t CellKey(const Pose& X_AB) const;
  /// Adds `count` samples to the cell of X_AB; returns false (and adds nothing) if outside.
  bool AddPose(const Pose& X_AB, uint32_t count = 1);
  /// Adds every count of `other` (same grid required; throws Error otherwise).
  void Merge(const ReachMap& other);

  /// Samples counted in the cell of X_AB; 0 outside the grid.
  uint32_t Count(const Pose& X_AB) const;
  /// False if no cell at the position p_AB (any orientation) has a count, or p_AB is outside the
  /// grid: then Count is 0 for every orientation there. One bit per position cell (the grid's
  /// x * y * z cells; up to kMaxPositionBits, beyond which it answers true inside the grid), so
  /// Count and the query's probes skip the orientation cell and the table lookup where nothing
  /// was reached.
  bool PositionReached(const Vec3& p_AB) const {
    int ix, iy, iz;
    if (!PositionCell(p_AB, &ix, &iy, &iz)) return false;
    return PositionBit(ix, iy, iz);
  }
  /// Drops the position bits and orientation groups (off: PositionReached is true inside the grid,
  /// Count looks every pose up) or rebuilds them from the cells (on): same answers, for the tests
  /// and benchmarks that compare.
  void UsePositionBits(bool on);
  /// Grids with more position cells than this keep no position bits (32 MiB of bits).
  static constexpr uint64_t kMaxPositionBits = uint64_t{1} << 28;
  /// With the position bits, grids of up to this many position cells also keep, per position cell,
  /// a 64-bit mask of the orientation groups (64 runs of consecutive orientation cells) that hold
  /// a reached cell (32 MiB at most; the default arms map: 2.4 MiB), so Count and CountNear skip
  /// the table lookup of most unreached (position, orientation) cells. Same answers.
  static constexpr uint64_t kMaxGroupPositions = uint64_t{1} << 22;
  /// Max count over the cell of X_AB and its neighbours: the 3x3x3 position cells around it times
  /// the orientation cells of R_AB rotated by +-bin_angle() about each axis of B (7 orientations,
  /// which reaches the adjacent orientation cells also across cube faces).
  uint32_t CountNear(const Pose& X_AB) const;
  /// Count(X_AB) / max_count() in [0, 1] (0 for an empty map): a relative reachability value.
  double Value(const Pose& X_AB) const;
  /// Count or CountNear for a batch (result[i] for X_AB[i]).
  std::vector<uint32_t> Counts(const std::vector<Pose>& X_AB, bool neighbours = false) const;
  bool IsReachable(const Pose& X_AB, const ReachQuery& query = {}) const;

  /// For chains whose root may translate freely in the x-y plane of frame A (the base map: the
  /// platform's planar translation): max count over all cells with the same z cell and
  /// orientation cell as X_AB, whatever their x and y. 0 if z is outside the grid.
  uint32_t CountFreeXY(const Pose& X_AB) const;

  /// A cut perpendicular to `axis_normal` (0/1/2) at `coordinate` (m, in A). With
  /// orientation_fraction == false values are the max count over orientations; with true, the
  /// fraction of orientation cells with a non-zero count. Throws Error if the cut misses the grid or
  /// has more than kReachMaxSliceCells cells.
  ReachSlice Slice(int axis_normal, double coordinate, bool orientation_fraction = false) const;

  /// Number of reached cells in each plane perpendicular to `axis_normal` (size dims()[axis]).
  std::vector<uint64_t> CellsPerPlane(int axis_normal) const;

  /// The non-zero cells sorted by key (the canonical content; equal maps give equal vectors).
  std::vector<std::pair<uint64_t, uint32_t>> SortedCells() const {
    return compact_ ? cells_.Sorted() : table_.Sorted();
  }

  /// Writes the map (schemas/reach_map.md). Throws Error naming the file on I/O failure.
  void Save(const std::string& path) const;
  /// Reads a map. Throws Error "load reach map 'path': ..." if the file is missing, truncated,
  /// corrupted (checksum), of another format version, or, when `expect_profile_sha256` /
  /// `expect_chain` are non-empty, built for another robot profile or chain.
  static ReachMap Load(const std::string& path, const std::string& expect_profile_sha256 = "",
                       const std::string& expect_chain = "");

 private:
  void Finish();  // compacts the cells, recomputes max_count_ and the free-xy table after bulk changes
  void Thaw();    // cells_ back into table_ (for AddPose and Merge)
  uint32_t CellCount(uint64_t key) const { return compact_ ? cells_.Get(key) : table_.Get(key); }
  template <typename F>
  void ForEachCell(F&& f) const {
    if (compact_) {
      cells_.ForEach(f);
    } else {
      table_.ForEach(f);
    }
  }
  // The position cell's index (ix * dims_y + iy) * dims_z + iz; a cell key is that times
  // n_ori_ plus the orientation cell.
  uint64_t PositionIndex(int ix, int iy, int iz) const {
    return (static_cast<uint64_t>(ix) * dims_[1] + iy) * dims_[2] + iz;
  }
  uint64_t KeyOf(int ix, int iy, int iz, int o) const { return PositionIndex(ix, iy, iz) * n_ori_ + o; }
  uint32_t NearImpl(const Pose& X_AB, uint32_t stop_at) const;  // CountNear, stops at >= stop_at
  bool PositionCell(const Vec3& p, int* ix, int* iy, int* iz) const;
  bool PositionBit(int ix, int iy, int iz) const {
    if (reached_positions_.empty()) return true;  // grid too large for the bits: no filter
    const uint64_t i = PositionIndex(ix, iy, iz);
    return (reached_positions_[i >> 6] >> (i & 63)) & 1u;
  }
  int OrientationGroup(uint64_t o) const { return static_cast<int>(o * 64 / n_ori_); }  // 0..63
  void MarkPosition(uint64_t key);  // sets the bit of key's position cell (if the bits are kept)
  void BuildPositionBits();         // the bits from the cells (none for grids beyond kMaxPositionBits)

  ReachGrid grid_;
  ReachMapInfo info_;
  So3Grid so3_;
  std::array<int, 3> dims_;
  uint64_t n_ori_ = 0;
  uint64_t total_cells_ = 0;
  CountTable table_;           // the cells while the map is built (and for huge grids)
  CompactCountTable cells_;    // the cells of a finished map (compact_)
  bool compact_ = false;
  CountTable free_xy_;  // key iz * n_ori + o -> max count over (ix, iy)
  // Bit (ix * dims_y + iy) * dims_z + iz: some orientation cell at that position has a count
  // (empty when the grid has more than kMaxPositionBits position cells).
  std::vector<uint64_t> reached_positions_;
  // Per position cell, bit g: a cell of orientation group g (OrientationGroup) has a count (empty
  // beyond kMaxGroupPositions position cells, or without the position bits).
  std::vector<uint64_t> orientation_groups_;
  uint32_t max_count_ = 0;

  friend class ReachMapIo;
};

/// Algorithm 1, line 3: the indices i of the right-hand candidates X_OR[i] (right grasp frame in
/// the object frame O) that are likely reachable while the left grasp frame is at X_OL, judged on
/// the arms map (A = L, B = R) at X_LR_i = X_OL^-1 * X_OR[i]. Indices are in increasing order.
std::vector<int> ReachableCandidates(const ReachMap& arms_map, const Pose& X_OL,
                                     const std::vector<Pose>& X_OR, const ReachQuery& query = {});

}  // namespace bigrasp
