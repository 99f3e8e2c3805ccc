// GraspDb's lean read path for the online query (src/query/grasp_summaries.h, docs/query.md): the
// 15 columns of a grasp the reachability predicate and the score need (GraspSummary; no contacts,
// no joints), through the R*Tree's groups (the ids listed by the object's groups whose box meets the
// query box, grasp_db_coa.cc) or a scan of the object's rows, the exact p_OC filter in SQL either
// way, and the counts the query's cost-based choice between the two needs. Fixed
// SQL, every value bound; one prepared statement per call and one GraspSummary reused for every row
// (cluster_extents is decoded in place from the column's blob, no per-row allocation): this is the
// query's hot path. Error lines read "query '<path>': <problem>".
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Conn;
using detail::FiniteColumn;
using detail::kPoseColumnNames;
using detail::OpScope;
using detail::Stmt;

namespace {

constexpr const char* kQueryOp = "query";

// Decodes the stored cluster_extents blob (float64[12], little-endian; schema 4) in place.
void ParseExtents(const Conn& c, const Stmt& s, int col, int64_t id, std::array<double, kClusterExtents>* out) {
  if (!s.IsBlob(col) || s.BlobSize(col) != static_cast<size_t>(detail::kExtentsBytes))
    c.Throw(StrCat("grasp ", id, ": cluster_extents is not a blob of 12 float64"));
  const unsigned char* p = s.BlobData(col);
  for (int k = 0; k < kClusterExtents; ++k) {
    (*out)[k] = detail::GetF64(p + 8 * k);
    if (!std::isfinite((*out)[k])) c.Throw(StrCat("grasp ", id, ": cluster_extents entry ", k, " is not a finite number"));
  }
}

constexpr const char* kSummaryColumns =
    "g.id, g.attempt, g.coa_x, g.coa_y, g.coa_z, g.coa_qw, g.coa_qx, g.coa_qy, g.coa_qz, g.epsilon, "
    "g.manip_left, g.manip_right, g.cluster_volume, g.cluster_extents, g.rest_pose";

}  // namespace

int64_t GraspDb::CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon) const {
  OpScope op(impl_->c, kQueryOp);
  Stmt s(impl_->c, "SELECT count(*) FROM grasps WHERE object_id = ?1 AND epsilon >= ?2");
  s.Bind(1, object_id);
  s.Bind(2, min_epsilon ? *min_epsilon : -HUGE_VAL);
  return s.Step() ? s.Int(0) : 0;
}

int64_t GraspDb::CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon,
                                   const std::vector<int64_t>& rest_poses) const {
  OpScope op(impl_->c, kQueryOp);
  // One fixed statement per pose (bound values), summed: no SQL built from the list.
  const double eps = min_epsilon ? *min_epsilon : -HUGE_VAL;
  Stmt none(impl_->c, "SELECT count(*) FROM grasps WHERE object_id = ?1 AND epsilon >= ?2 AND rest_pose IS NULL");
  none.Bind(1, object_id);
  none.Bind(2, eps);
  int64_t n = none.Step() ? none.Int(0) : 0;
  for (const int64_t k : rest_poses) {
    Stmt s(impl_->c, "SELECT count(*) FROM grasps WHERE object_id = ?1 AND epsilon >= ?2 AND rest_pose = ?3");
    s.Bind(1, object_id);
    s.Bind(2, eps);
    s.Bind(3, k);
    n += s.Step() ? s.Int(0) : 0;
  }
  return n;
}

int64_t GraspDb::CountCoaRtreeBox(int64_t object_id, const Box3& b, int64_t limit) const {
  OpScope op(impl_->c, kQueryOp);
  int64_t n = 0;
  for (const auto& [first, last] : detail::CoaRuns(impl_->c, object_id, b)) {
    n += last - first + 1;
    if (n >= limit) return limit;
  }
  return n;
}

void GraspDb::ForEachSummary(int64_t object_id, std::optional<double> min_epsilon, const std::optional<Box3>& b,
                             bool use_rtree, const std::function<void(const GraspSummary&)>& visit) const {
  Conn& c = impl_->c;
  OpScope op(c, kQueryOp);
  // Fixed statements; -inf stands for "no epsilon bound" so one statement serves both cases.
  const double eps = min_epsilon ? *min_epsilon : -HUGE_VAL;
  const std::string sql =
      !b ? std::string("SELECT ") + kSummaryColumns +
               " FROM grasps AS g WHERE g.object_id = ?7 AND g.epsilon >= ?8 ORDER BY g.id"
         : std::string("SELECT ") + kSummaryColumns + " FROM grasps AS g WHERE " +
               // R*Tree: a rowid range per group run ('+' keeps SQLite from the (object, epsilon)
               // index there); scan: the object's rows through that index.
               (use_rtree ? "g.id BETWEEN ?9 AND ?10 AND +g.object_id = ?7 AND +g.epsilon >= ?8 "
                          : "g.object_id = ?7 AND g.epsilon >= ?8 ") +
               "AND g.coa_x BETWEEN ?1 AND ?2 AND g.coa_y BETWEEN ?3 AND ?4 AND g.coa_z BETWEEN ?5 AND ?6 "
               "ORDER BY g.id";
  Stmt s(c, sql.c_str());
  if (b) {
    s.Bind(1, b->min.x());
    s.Bind(2, b->max.x());
    s.Bind(3, b->min.y());
    s.Bind(4, b->max.y());
    s.Bind(5, b->min.z());
    s.Bind(6, b->max.z());
  }
  s.Bind(7, object_id);
  s.Bind(8, eps);
  // The R*Tree path: the ids listed by the object's groups that meet the box, as sorted disjoint
  // runs of consecutive ids (ascending id order overall); the scan: one pass, everything.
  std::vector<std::pair<int64_t, int64_t>> ranges;
  if (b && use_rtree) {
    ranges = detail::CoaRuns(c, object_id, *b);
  } else {
    ranges.emplace_back(0, 0);
  }
  GraspSummary g;
  for (const auto& [first, last] : ranges) {
    if (b && use_rtree) s.Bind(9, first).Bind(10, last);
    while (s.Step()) {
      g.id = s.Int(0);
      g.attempt = s.Int(1);
      // Finite numbers only (FiniteColumn): a damaged row fails the query with one line naming it.
      double* const coa[] = {&g.X_OC.x, &g.X_OC.y, &g.X_OC.z, &g.X_OC.qw, &g.X_OC.qx, &g.X_OC.qy, &g.X_OC.qz};
      for (int k = 0; k < 7; ++k) *coa[k] = FiniteColumn(c, s, 2 + k, g.id, kPoseColumnNames[14 + k]);
      g.epsilon = FiniteColumn(c, s, 9, g.id, "epsilon");
      g.manip_left = FiniteColumn(c, s, 10, g.id, "manip_left");
      g.manip_right = FiniteColumn(c, s, 11, g.id, "manip_right");
      g.cluster_volume = FiniteColumn(c, s, 12, g.id, "cluster_volume");
      ParseExtents(c, s, 13, g.id, &g.cluster_extents);
      g.rest_pose = s.OptInt(14);
      visit(g);
    }
    s.ResetKeepBindings();
  }
}

}  // namespace bigrasp::db
