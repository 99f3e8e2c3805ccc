#include "reach/reach_map.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "reach/radix_sort.h"

namespace bigrasp {

std::array<int, 3> ReachGrid::dims() const {
  std::array<int, 3> d{};
  for (int k = 0; k < 3; ++k) {
    const double cells = std::ceil((upper[k] - lower[k]) / cell_size - 1e-9);
    d[k] = std::max(1, static_cast<int>(std::min(cells, 1e9)));
  }
  return d;
}

void ReachGrid::Validate(const std::string& what) const {
  if (!lower.allFinite() || !upper.allFinite()) Fail(what, ": grid bounds are not finite");
  for (int k = 0; k < 3; ++k) {
    if (!(upper[k] > lower[k])) {
      Fail(what, ": grid upper bound ", upper[k], " <= lower bound ", lower[k], " on axis ", "xyz"[k]);
    }
  }
  if (!(cell_size > 0.0) || !std::isfinite(cell_size)) {
    Fail(what, ": cell size ", cell_size, " m; expected > 0");
  }
  if (orientation_divisions < 1 || orientation_divisions > 256) {
    Fail(what, ": orientation divisions ", orientation_divisions, "; expected 1..256");
  }
  double total = 4.0 * std::pow(orientation_divisions, 3);
  for (int k = 0; k < 3; ++k) {
    const double cells = std::ceil((upper[k] - lower[k]) / cell_size);
    // Slices and per-plane counts are dense along an axis (a forged map header asked for 10^9).
    if (cells > kReachMaxCellsPerAxis) {
      Fail(what, ": grid has ", cells, " cells along ", "xyz"[k], "; at most ", kReachMaxCellsPerAxis,
           " per axis are supported (coarser cells?)");
    }
    total *= cells;
  }
  if (total > std::ldexp(1.0, 62)) {
    Fail(what, ": grid has ", total, " cells; at most 2^62 are supported (coarser cells?)");
  }
}

ReachMap::ReachMap(const ReachGrid& grid, ReachMapInfo info)
    : grid_(grid), info_(std::move(info)), so3_((grid.Validate("reach map"), grid.orientation_divisions)) {
  dims_ = grid_.dims();
  n_ori_ = static_cast<uint64_t>(so3_.num_cells());
  total_cells_ = static_cast<uint64_t>(dims_[0]) * dims_[1] * dims_[2] * n_ori_;
}

bool ReachMap::PositionCell(const Vec3& p, int* ix, int* iy, int* iz) const {
  int idx[3];
  for (int k = 0; k < 3; ++k) {
    const double f = (p[k] - grid_.lower[k]) / grid_.cell_size;
    if (!(f >= 0.0) || f >= dims_[k]) return false;  // also rejects NaN
    idx[k] = std::min(static_cast<int>(f), dims_[k] - 1);
  }
  *ix = idx[0];
  *iy = idx[1];
  *iz = idx[2];
  return true;
}

void ReachMap::MarkPosition(uint64_t key) {
  if (reached_positions_.empty()) return;
  const uint64_t i = key / n_ori_;
  reached_positions_[i >> 6] |= uint64_t{1} << (i & 63);
  if (!orientation_groups_.empty()) orientation_groups_[i] |= uint64_t{1} << OrientationGroup(key % n_ori_);
}

void ReachMap::BuildPositionBits() {
  const uint64_t positions = total_cells_ / n_ori_;
  reached_positions_.clear();
  orientation_groups_.clear();
  if (positions > kMaxPositionBits) return;
  reached_positions_.assign((positions + 63) / 64, 0);
  if (positions <= kMaxGroupPositions) orientation_groups_.assign(positions, 0);
  ForEachCell([&](uint64_t key, uint32_t) { MarkPosition(key); });
}

void ReachMap::UsePositionBits(bool on) {
  if (on) {
    BuildPositionBits();
  } else {
    reached_positions_.clear();
    reached_positions_.shrink_to_fit();
    orientation_groups_.clear();
    orientation_groups_.shrink_to_fit();
  }
}

uint64_t ReachMap::CellKey(const Pose& X_AB) const {
  int ix, iy, iz;
  if (!PositionCell(X_AB.translation(), &ix, &iy, &iz)) return kOutside;
  return KeyOf(ix, iy, iz, so3_.CellOf(Quat(X_AB.linear())));
}

bool ReachMap::AddPose(const Pose& X_AB, uint32_t count) {
  const uint64_t key = CellKey(X_AB);
  if (key == kOutside) return false;
  if (compact_) Thaw();
  table_.Add(key, count);
  MarkPosition(key);
  const uint32_t c = table_.Get(key);
  max_count_ = std::max(max_count_, c);
  const uint64_t o = key % n_ori_;
  const uint64_t iz = (key / n_ori_) % dims_[2];
  free_xy_.Max(iz * n_ori_ + o, c);
  return true;
}

void ReachMap::Merge(const ReachMap& other) {
  if (other.dims_ != dims_ || other.n_ori_ != n_ori_ || !(other.grid_.lower == grid_.lower) ||
      other.grid_.cell_size != grid_.cell_size) {
    Fail("merge reach maps: the grids differ (bounds, cell size or orientation divisions)");
  }
  if (compact_) Thaw();
  table_.Reserve(table_.size() + other.num_cells());
  other.ForEachCell([&](uint64_t key, uint32_t c) { table_.Add(key, c); });
  Finish();
}

void ReachMap::Thaw() {
  table_ = CountTable();
  table_.Reserve(cells_.size());
  cells_.ForEach([&](uint64_t key, uint32_t c) { table_.Add(key, c); });
  cells_ = CompactCountTable();
  compact_ = false;
}

void ReachMap::UseCompactCells(bool on) {
  if (on == compact_) return;
  if (on) {
    Finish();
  } else {
    Thaw();
  }
}

void ReachMap::Finish() {
  if (!compact_ && total_cells_ <= CompactCountTable::kMaxKey) {
    cells_ = CompactCountTable(table_);
    table_ = CountTable();
    compact_ = true;
  }
  max_count_ = 0;
  free_xy_.Clear();
  BuildPositionBits();
  ForEachCell([&](uint64_t key, uint32_t c) {
    max_count_ = std::max(max_count_, c);
    const uint64_t o = key % n_ori_;
    const uint64_t iz = (key / n_ori_) % dims_[2];
    free_xy_.Max(iz * n_ori_ + o, c);
  });
}

uint32_t ReachMap::Count(const Pose& X_AB) const {
  int ix, iy, iz;
  if (!PositionCell(X_AB.translation(), &ix, &iy, &iz) || !PositionBit(ix, iy, iz)) return 0;
  const int o = so3_.CellOf(Quat(X_AB.linear()));
  if (!orientation_groups_.empty()) {
    if (!((orientation_groups_[PositionIndex(ix, iy, iz)] >> OrientationGroup(o)) & 1u)) return 0;
  }
  return CellCount(KeyOf(ix, iy, iz, o));
}

uint32_t ReachMap::CountNear(const Pose& X_AB) const { return NearImpl(X_AB, 0xFFFFFFFFu); }

uint32_t ReachMap::NearImpl(const Pose& X_AB, uint32_t stop_at) const {
  if (!X_AB.translation().allFinite()) return 0;
  // The reached ones among the 3x3x3 position cells around p first (one bit each): most probes of
  // the planner's filter find none, and then need neither the seven orientation cells (seven
  // rotations and quaternions) nor a table lookup.
  const Vec3 p = X_AB.translation();
  int c[3];
  for (int k = 0; k < 3; ++k) c[k] = static_cast<int>(std::floor((p[k] - grid_.lower[k]) / grid_.cell_size));
  uint64_t positions[27];
  int n_pos = 0;
  for (int dx = -1; dx <= 1; ++dx) {
    const int ix = c[0] + dx;
    if (ix < 0 || ix >= dims_[0]) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      const int iy = c[1] + dy;
      if (iy < 0 || iy >= dims_[1]) continue;
      for (int dz = -1; dz <= 1; ++dz) {
        const int iz = c[2] + dz;
        if (iz < 0 || iz >= dims_[2]) continue;
        if (PositionBit(ix, iy, iz)) positions[n_pos++] = PositionIndex(ix, iy, iz);
      }
    }
  }
  if (n_pos == 0) return 0;
  // Orientation cells of R_AB and of R_AB rotated by +-one bin about each axis of B.
  int ori[7];
  int n_ori = 0;
  const Mat3 R_AB = X_AB.linear();
  const double step = so3_.bin_angle();
  for (int k = -1; k < 6; ++k) {
    Mat3 R = R_AB;
    if (k >= 0) {
      const double angle = (k % 2 == 0) ? step : -step;
      R = R_AB * Eigen::AngleAxisd(angle, Vec3::Unit(k / 2)).toRotationMatrix();
    }
    const int o = so3_.CellOf(Quat(R));
    if (std::find(ori, ori + n_ori, o) == ori + n_ori) ori[n_ori++] = o;
  }
  // Per position, the orientation groups with a reached cell (a 64-bit mask per position cell,
  // small enough to stay in cache): most (position, orientation) pairs need no table lookup.
  uint64_t group_bit[7];
  for (int j = 0; j < n_ori; ++j) group_bit[j] = uint64_t{1} << OrientationGroup(ori[j]);
  uint32_t best = 0;
  for (int i = 0; i < n_pos; ++i) {
    const uint64_t groups = orientation_groups_.empty() ? ~uint64_t{0} : orientation_groups_[positions[i]];
    for (int j = 0; j < n_ori; ++j) {
      if (!(groups & group_bit[j])) continue;  // no reached cell in the group: count 0
      best = std::max(best, CellCount(positions[i] * n_ori_ + ori[j]));
      if (best >= stop_at) return best;
    }
  }
  return best;
}

double ReachMap::Value(const Pose& X_AB) const {
  return max_count_ == 0 ? 0.0 : static_cast<double>(Count(X_AB)) / max_count_;
}

std::vector<uint32_t> ReachMap::Counts(const std::vector<Pose>& X_AB, bool neighbours) const {
  std::vector<uint32_t> out(X_AB.size());
  for (size_t i = 0; i < X_AB.size(); ++i) out[i] = neighbours ? CountNear(X_AB[i]) : Count(X_AB[i]);
  return out;
}

bool ReachMap::IsReachable(const Pose& X_AB, const ReachQuery& query) const {
  const uint32_t need = std::max<uint32_t>(query.min_count, 1);
  // With neighbours: stop at the first cell that is reachable enough (the centre cell first).
  if (query.neighbours) return Count(X_AB) >= need || NearImpl(X_AB, need) >= need;
  return Count(X_AB) >= need;
}

uint32_t ReachMap::CountFreeXY(const Pose& X_AB) const {
  const double f = (X_AB.translation().z() - grid_.lower.z()) / grid_.cell_size;
  if (!(f >= 0.0) || f >= dims_[2]) return 0;
  const uint64_t iz = std::min(static_cast<int>(f), dims_[2] - 1);
  return free_xy_.Get(iz * n_ori_ + so3_.CellOf(Quat(X_AB.linear())));
}

ReachSlice ReachMap::Slice(int axis_normal, double coordinate, bool orientation_fraction) const {
  if (axis_normal < 0 || axis_normal > 2) Fail("reach map slice: axis ", axis_normal, "; expected 0, 1 or 2");
  const double f = (coordinate - grid_.lower[axis_normal]) / grid_.cell_size;
  if (!(f >= 0.0) || f >= dims_[axis_normal]) {
    Fail("reach map slice: ", "xyz"[axis_normal], " = ", coordinate, " m is outside the grid [",
         grid_.lower[axis_normal], ", ", grid_.lower[axis_normal] + dims_[axis_normal] * grid_.cell_size, ")");
  }
  const int cut = std::min(static_cast<int>(f), dims_[axis_normal] - 1);
  ReachSlice s;
  s.axis_normal = axis_normal;
  s.axis_u = axis_normal == 0 ? 1 : 0;
  s.axis_v = axis_normal == 2 ? 1 : 2;
  if (static_cast<uint64_t>(dims_[s.axis_u]) * dims_[s.axis_v] > kReachMaxSliceCells) {
    Fail("reach map slice: the cut has ", dims_[s.axis_u], " x ", dims_[s.axis_v], " cells; at most ",
         kReachMaxSliceCells, " are supported (a map with coarser cells?)");
  }
  s.coordinate = coordinate;
  s.u0 = grid_.lower[s.axis_u];
  s.v0 = grid_.lower[s.axis_v];
  s.cell = grid_.cell_size;
  s.values = MatX::Zero(dims_[s.axis_u], dims_[s.axis_v]);
  ForEachCell([&](uint64_t key, uint32_t c) {
    uint64_t rest = key / n_ori_;
    int idx[3];
    idx[2] = static_cast<int>(rest % dims_[2]);
    rest /= dims_[2];
    idx[1] = static_cast<int>(rest % dims_[1]);
    idx[0] = static_cast<int>(rest / dims_[1]);
    if (idx[axis_normal] != cut) return;
    double& v = s.values(idx[s.axis_u], idx[s.axis_v]);
    if (orientation_fraction) {
      v += 1.0 / static_cast<double>(n_ori_);
    } else {
      v = std::max(v, static_cast<double>(c));
    }
  });
  return s;
}

std::vector<uint64_t> ReachMap::CellsPerPlane(int axis_normal) const {
  if (axis_normal < 0 || axis_normal > 2) Fail("reach map planes: axis ", axis_normal, "; expected 0, 1 or 2");
  std::vector<uint64_t> out(dims_[axis_normal], 0);
  ForEachCell([&](uint64_t key, uint32_t) {
    uint64_t rest = key / n_ori_;
    int idx[3];
    idx[2] = static_cast<int>(rest % dims_[2]);
    rest /= dims_[2];
    idx[1] = static_cast<int>(rest % dims_[1]);
    idx[0] = static_cast<int>(rest / dims_[1]);
    ++out[idx[axis_normal]];
  });
  return out;
}

ReachMap ReachMap::Build(const ReachGrid& grid, ReachMapInfo info,
                         const PoseSamplerFactory& sampler_factory, const ReachBuildOptions& options) {
  const PoseBatchSamplerFactory batched = [&sampler_factory]() -> PoseBatchSampler {
    return [sample = sampler_factory()](Rng& rng, int n, Pose* X_AB, bool* ok) {
      for (int i = 0; i < n; ++i) ok[i] = sample(rng, &X_AB[i]);
    };
  };
  return Build(grid, std::move(info), batched, options);
}

namespace {

// Bucketed counting (ReachBuildOptions::hash_tables == false): cell keys < 2^32 - 1, bucket
// key >> shift. A worker appends raw keys to its buckets; past raw_keys_per_worker raw keys it
// sorts and run-length counts them into its sorted (key, count) runs, so memory stays bounded
// for any number of samples.
constexpr size_t kTargetBuckets = 2048;

using CellRun = std::vector<std::pair<uint32_t, uint32_t>>;  // sorted by key, keys unique

uint32_t SaturatingSum(uint64_t a, uint64_t b) {
  const uint64_t v = a + b;
  return v > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<uint32_t>(v);
}

// Sorts `keys` (which differ only in their low `bits` bits: one bucket's) and appends their
// (key, multiplicity) runs to `out` (keys ascending).
void CountSortedKeys(std::vector<uint32_t>* keys, int bits, CellRun* out) {
  if (keys->size() < 256) {
    std::sort(keys->begin(), keys->end());
  } else {
    RadixSortBy(keys, bits, [](uint32_t k) { return k; });
  }
  for (size_t i = 0; i < keys->size();) {
    size_t j = i + 1;
    while (j < keys->size() && (*keys)[j] == (*keys)[i]) ++j;
    out->emplace_back((*keys)[i], static_cast<uint32_t>(std::min<size_t>(j - i, 0xFFFFFFFFu)));
    i = j;
  }
}

// The union of sorted runs, counts of equal keys added (saturating).
CellRun MergeRuns(const CellRun& a, const CellRun& b) {
  CellRun out;
  out.reserve(a.size() + b.size());
  size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j == b.size() || (i < a.size() && a[i].first < b[j].first)) {
      out.push_back(a[i++]);
    } else if (i == a.size() || b[j].first < a[i].first) {
      out.push_back(b[j++]);
    } else {
      out.emplace_back(a[i].first, SaturatingSum(a[i].second, b[j].second));
      ++i;
      ++j;
    }
  }
  return out;
}

}  // namespace

ReachMap ReachMap::Build(const ReachGrid& grid, ReachMapInfo info,
                         const PoseBatchSamplerFactory& sampler_factory, const ReachBuildOptions& options) {
  ReachMap result(grid, std::move(info));
  const uint64_t total = options.samples;
  const uint64_t blocks = (total + kBuildBlock - 1) / kBuildBlock;
  const uint64_t seed = options.seed;
  const bool bucketed = !options.hash_tables && result.total_cells_ <= CompactCountTable::kMaxKey;
  int shift = 0;
  while ((result.total_cells_ >> shift) >= kTargetBuckets) ++shift;
  const size_t n_buckets = bucketed ? static_cast<size_t>((result.total_cells_ >> shift) + 1) : 0;

  struct Local {
    PoseBatchSampler sampler;
    CountTable table;                           // hash_tables
    std::vector<std::vector<uint32_t>> raw;     // bucketed: raw keys per bucket
    std::vector<CellRun> runs;                  // bucketed: counted keys per bucket
    size_t raw_keys = 0;
    uint64_t accepted = 0, rejected = 0, out_of_bounds = 0;

    void FlushRaw(int shift) {
      for (size_t b = 0; b < raw.size(); ++b) {
        if (raw[b].empty()) continue;
        CellRun counted;
        CountSortedKeys(&raw[b], shift, &counted);
        runs[b] = runs[b].empty() ? std::move(counted) : MergeRuns(runs[b], counted);
        raw[b].clear();
      }
      raw_keys = 0;
    }
  };
  tbb::enumerable_thread_specific<std::unique_ptr<Local>> locals;
  std::atomic<uint64_t> done{0};
  std::mutex progress_mutex;
  auto last_report = std::chrono::steady_clock::now();

  auto body = [&](const tbb::blocked_range<uint64_t>& range) {
    std::unique_ptr<Local>& lp = locals.local();
    if (!lp) {
      lp = std::make_unique<Local>();
      lp->sampler = sampler_factory();
      if (bucketed) {
        lp->raw.resize(n_buckets);
        lp->runs.resize(n_buckets);
      } else {
        lp->table.Reserve(std::min<uint64_t>(total, uint64_t{1} << 20));
      }
    }
    Local& local = *lp;
    constexpr int kChunk = 64;
    Pose X_AB[kChunk];
    bool ok[kChunk];
    for (uint64_t b = range.begin(); b != range.end(); ++b) {
      Rng rng = Rng::ForStream(seed, b);
      const uint64_t n = std::min(kBuildBlock, total - b * kBuildBlock);
      if (!bucketed) local.table.Reserve(local.table.size() + n);  // no rehash between a prefetch and its Add
      // Hash tables: keys are computed in small batches and their slots prefetched before
      // counting (the table is far larger than the caches).
      constexpr int kBatch = 16;
      uint64_t keys[kBatch];
      int pending = 0;
      auto flush = [&] {
        for (int k = 0; k < pending; ++k) local.table.Add(keys[k]);
        pending = 0;
      };
      for (uint64_t first = 0; first < n; first += kChunk) {
        const int m = static_cast<int>(std::min<uint64_t>(kChunk, n - first));
        local.sampler(rng, m, X_AB, ok);
        for (int i = 0; i < m; ++i) {
          if (!ok[i]) {
            ++local.rejected;
            continue;
          }
          const uint64_t key = result.CellKey(X_AB[i]);
          if (key == kOutside) {
            ++local.out_of_bounds;
            continue;
          }
          ++local.accepted;
          if (bucketed) {
            local.raw[key >> shift].push_back(static_cast<uint32_t>(key));
            ++local.raw_keys;
          } else {
            local.table.Prefetch(key);
            keys[pending++] = key;
            if (pending == kBatch) flush();
          }
        }
      }
      flush();
      if (local.raw_keys >= options.raw_keys_per_worker) local.FlushRaw(shift);
      const uint64_t now_done = done.fetch_add(n) + n;
      if (options.progress && progress_mutex.try_lock()) {
        std::lock_guard<std::mutex> guard(progress_mutex, std::adopt_lock);
        const auto now = std::chrono::steady_clock::now();
        if (now - last_report > std::chrono::milliseconds(500)) {
          last_report = now;
          options.progress(now_done, total);
        }
      }
    }
  };
  const int threads = options.threads > 0 ? options.threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  arena.execute([&] { tbb::parallel_for(tbb::blocked_range<uint64_t>(0, blocks, 1), body); });

  // Merge: adding counts is commutative, so the content does not depend on which thread did what.
  std::vector<Local*> parts;
  for (auto& lp : locals)
    if (lp) parts.push_back(lp.get());
  ReachMapInfo& out = result.info_;
  out.seed = seed;
  out.samples = total;
  out.accepted = out.rejected = out.out_of_bounds = 0;
  for (const Local* part : parts) {
    out.accepted += part->accepted;
    out.rejected += part->rejected;
    out.out_of_bounds += part->out_of_bounds;
  }
  if (bucketed) {
    // Per bucket (in parallel): every worker's raw keys counted, merged with the workers' runs.
    std::vector<CellRun> cells(n_buckets);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, n_buckets, 16), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<uint32_t> keys;
        for (size_t bk = r.begin(); bk != r.end(); ++bk) {
          keys.clear();
          for (Local* part : parts) {
            keys.insert(keys.end(), part->raw[bk].begin(), part->raw[bk].end());
            std::vector<uint32_t>().swap(part->raw[bk]);
          }
          CellRun merged;
          CountSortedKeys(&keys, shift, &merged);
          for (Local* part : parts) {
            if (part->runs[bk].empty()) continue;
            merged = MergeRuns(merged, part->runs[bk]);
            CellRun().swap(part->runs[bk]);
          }
          cells[bk] = std::move(merged);
        }
      });
    });
    size_t n_cells = 0;
    for (const CellRun& c : cells) n_cells += c.size();
    result.cells_.Init(n_cells);
    constexpr size_t kBatch = size_t{1} << 20;
    std::vector<uint64_t> packed;
    packed.reserve(kBatch);
    for (CellRun& c : cells) {
      for (const auto& [key, count] : c) {
        packed.push_back(uint64_t{key} << 32 | count);
        if (packed.size() == kBatch) result.cells_.AddPacked(&packed);
      }
      CellRun().swap(c);
    }
    result.cells_.AddPacked(&packed);
    result.table_ = CountTable();
    result.compact_ = true;
  } else {
    std::sort(parts.begin(), parts.end(),
              [](const Local* a, const Local* b) { return a->table.size() > b->table.size(); });
    for (size_t i = 0; i < parts.size(); ++i) {
      if (i == 0) {
        result.table_ = std::move(parts[0]->table);
      } else {
        result.table_.Merge(parts[i]->table);
        parts[i]->table = CountTable();
      }
    }
  }
  result.Finish();
  if (options.progress) options.progress(total, total);
  return result;
}

std::vector<int> ReachableCandidates(const ReachMap& arms_map, const Pose& X_OL,
                                     const std::vector<Pose>& X_OR, const ReachQuery& query) {
  const Pose X_LO = X_OL.inverse();
  std::vector<int> out;
  for (size_t i = 0; i < X_OR.size(); ++i) {
    const Pose X_LR = X_LO * X_OR[i];
    if (arms_map.IsReachable(X_LR, query)) out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace bigrasp
