// The Center of Arms R*Tree of schema 7 (schemas/grasp_db.sql, docs/database.md "The R*Tree"): one
// box per group of up to kCoaGroupSize grasps of one object (the object its fourth dimension), the
// group's ids as decimal text.
// Written by InsertGrasps (per batch) and by the migration to 7 (per object): each object's
// grasps split at the median of the longest side until a part has at most kCoaGroupSize (a k-d
// split); read as sorted id runs.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "core/strings.h"
#include "db/grasp_db_internal.h"

namespace bigrasp::db::detail {
namespace {

// Splits idx[begin, end) (indices into e, one object's) at the median of the longest side of its
// box until a part holds at most kCoaGroupSize grasps (a k-d split: parts of 16..32 grasps with
// compact boxes); calls leaf(begin, end) for each part, in order. Ties by id: deterministic.
template <typename Leaf>
void SplitCoa(const std::vector<CoaEntry>& e, std::vector<size_t>& idx, size_t begin, size_t end, const Leaf& leaf) {
  if (end - begin <= static_cast<size_t>(kCoaGroupSize)) {
    leaf(begin, end);
    return;
  }
  auto coord = [&](size_t i, int axis) { return axis == 0 ? e[i].x : axis == 1 ? e[i].y : e[i].z; };
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (size_t k = begin; k < end; ++k) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], coord(idx[k], a));
      hi[a] = std::max(hi[a], coord(idx[k], a));
    }
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  const size_t mid = begin + (end - begin) / 2;
  std::nth_element(idx.begin() + begin, idx.begin() + mid, idx.begin() + end, [&](size_t a, size_t b) {
    const double ca = coord(a, axis), cb = coord(b, axis);
    return ca != cb ? ca < cb : e[a].id < e[b].id;
  });
  SplitCoa(e, idx, begin, mid, leaf);
  SplitCoa(e, idx, mid, end, leaf);
}

}  // namespace

const char* CoaGroupInsertSql() {
  return "INSERT INTO grasps_coa_rtree (min_x, max_x, min_y, max_y, min_z, max_z, min_object, max_object, object_id, "
         "ids) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?7, ?7, ?8)";
}

void InsertCoaGroups(Stmt& insert, const std::vector<CoaEntry>& entries) {
  std::vector<size_t> idx(entries.size());
  std::iota(idx.begin(), idx.end(), size_t{0});
  std::stable_sort(idx.begin(), idx.end(),
                   [&](size_t a, size_t b) { return entries[a].object_id < entries[b].object_id; });
  std::vector<int64_t> ids;
  std::string text;
  auto write = [&](size_t g, size_t g_end) {
    double bl[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, bh[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    ids.clear();
    for (size_t i = g; i < g_end; ++i) {
      const CoaEntry& e = entries[idx[i]];
      const double v[3] = {e.x, e.y, e.z};
      for (int k = 0; k < 3; ++k) {
        bl[k] = std::min(bl[k], v[k]);
        bh[k] = std::max(bh[k], v[k]);
      }
      ids.push_back(e.id);
    }
    std::sort(ids.begin(), ids.end());
    text.clear();
    for (const int64_t id : ids) {
      if (!text.empty()) text += ',';
      text += std::to_string(id);
    }
    for (int k = 0; k < 3; ++k) insert.Bind(1 + 2 * k, bl[k]).Bind(2 + 2 * k, bh[k]);
    insert.Bind(7, entries[idx[g]].object_id).Bind(8, text);
    try {
      insert.Run();
    } catch (...) {
      insert.Reset();
      throw;
    }
  };
  for (size_t begin = 0; begin < idx.size();) {  // per object
    size_t end = begin;
    while (end < idx.size() && entries[idx[end]].object_id == entries[idx[begin]].object_id) ++end;
    SplitCoa(entries, idx, begin, end, write);
    begin = end;
  }
}

bool ParseCoaIds(const char* text, std::vector<int64_t>* out) {
  if (!text || !*text) return false;
  const char* p = text;
  while (true) {
    if (*p < '0' || *p > '9') return false;
    int64_t v = 0;
    int digits = 0;
    while (*p >= '0' && *p <= '9') {
      if (++digits > 18) return false;
      v = 10 * v + (*p++ - '0');
    }
    out->push_back(v);
    if (*p == '\0') return true;
    if (*p++ != ',') return false;
  }
}

std::vector<std::pair<int64_t, int64_t>> CoaRuns(const Conn& c, int64_t object_id, const Box3& b) {
  Stmt s(c,
         "SELECT ids FROM grasps_coa_rtree WHERE max_x >= ?1 AND min_x <= ?2 "
         "AND max_y >= ?3 AND min_y <= ?4 AND max_z >= ?5 AND min_z <= ?6 AND max_object >= ?7 AND min_object <= ?7 "
         "AND object_id = ?7");
  for (int i = 0; i < 3; ++i) s.Bind(1 + 2 * i, b.min[i]).Bind(2 + 2 * i, b.max[i]);
  s.Bind(7, object_id);
  std::vector<int64_t> ids;
  while (s.Step()) {
    if (!ParseCoaIds(reinterpret_cast<const char*>(sqlite3_column_text(s.raw(), 0)), &ids))
      c.Throw("R*Tree group without a valid id list (grasps_coa_rtree damaged; run 'bigrasp db verify')");
  }
  std::sort(ids.begin(), ids.end());
  std::vector<std::pair<int64_t, int64_t>> runs;
  for (const int64_t id : ids) {
    if (!runs.empty() && id <= runs.back().second + 1) {
      runs.back().second = std::max(runs.back().second, id);
    } else {
      runs.emplace_back(id, id);
    }
  }
  return runs;
}

}  // namespace bigrasp::db::detail
