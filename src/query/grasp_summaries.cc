#include "query/grasp_summaries.h"

#include <sqlite3.h>

#include <cstdlib>

#include "core/error.h"
#include "db/grasp_db.h"

namespace bigrasp::query::detail {

struct GraspSummaryReader::Impl {
  sqlite3* db = nullptr;
  std::string path;
  [[noreturn]] void Throw() const { Fail("query '", path, "': ", db ? sqlite3_errmsg(db) : "out of memory"); }
};

namespace {

class Stmt {
 public:
  Stmt(const GraspSummaryReader::Impl& c, const char* sql) : c_(c) {
    if (sqlite3_prepare_v2(c.db, sql, -1, &s_, nullptr) != SQLITE_OK) c.Throw();
  }
  ~Stmt() { sqlite3_finalize(s_); }
  void Bind(int i, double v) { Check(sqlite3_bind_double(s_, i, v)); }
  void Bind(int i, int64_t v) { Check(sqlite3_bind_int64(s_, i, v)); }
  bool Step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    c_.Throw();
  }
  sqlite3_stmt* get() const { return s_; }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) c_.Throw();
  }
  const GraspSummaryReader::Impl& c_;
  sqlite3_stmt* s_ = nullptr;
};

// Parses the stored JSON array of 12 numbers (written by the db layer as "[a,b,...]").
void ParseExtents(const char* text, int64_t id, const std::string& path,
                  std::array<double, db::kClusterExtents>* out) {
  const char* p = text ? text : "";
  while (*p == ' ') ++p;
  if (*p != '[') Fail("query '", path, "': grasp ", id, ": cluster_extents is not a JSON array");
  ++p;
  for (int k = 0; k < db::kClusterExtents; ++k) {
    char* end = nullptr;
    (*out)[k] = std::strtod(p, &end);
    if (end == p) Fail("query '", path, "': grasp ", id, ": cluster_extents entry ", k, " is not a number");
    p = end;
    while (*p == ' ') ++p;
    if (k + 1 < db::kClusterExtents) {
      if (*p != ',') Fail("query '", path, "': grasp ", id, ": cluster_extents has fewer than 12 numbers");
      ++p;
    }
  }
  while (*p == ' ') ++p;
  if (*p != ']') Fail("query '", path, "': grasp ", id, ": cluster_extents has more than 12 numbers");
}

constexpr const char* kColumns =
    "g.id, g.attempt, g.coa_x, g.coa_y, g.coa_z, g.coa_qw, g.coa_qx, g.coa_qy, g.coa_qz, g.epsilon, "
    "g.manip_left, g.manip_right, g.cluster_volume, g.cluster_extents, g.rest_pose";

}  // namespace

GraspSummaryReader::GraspSummaryReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  if (sqlite3_open_v2(path.c_str(), &impl_->db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) impl_->Throw();
  sqlite3_busy_timeout(impl_->db, 30000);
  Stmt v(*impl_, "PRAGMA user_version");
  const int64_t version = v.Step() ? sqlite3_column_int64(v.get(), 0) : 0;
  if (version != db::GraspDb::SchemaVersion())
    Fail("query '", path, "': schema version ", version, "; expected ", db::GraspDb::SchemaVersion());
}

GraspSummaryReader::~GraspSummaryReader() {
  if (impl_ && impl_->db) sqlite3_close(impl_->db);
}

int64_t GraspSummaryReader::CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon) const {
  Stmt s(*impl_, "SELECT count(*) FROM grasps WHERE object_id = ?1 AND epsilon >= ?2");
  s.Bind(1, object_id);
  s.Bind(2, min_epsilon ? *min_epsilon : -HUGE_VAL);
  return s.Step() ? sqlite3_column_int64(s.get(), 0) : 0;
}

int64_t GraspSummaryReader::CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon,
                                              const std::vector<int64_t>& rest_poses) const {
  // One fixed statement per pose (bound values), summed: no SQL built from the list.
  const double eps = min_epsilon ? *min_epsilon : -HUGE_VAL;
  Stmt none(*impl_, "SELECT count(*) FROM grasps WHERE object_id = ?1 AND epsilon >= ?2 AND rest_pose IS NULL");
  none.Bind(1, object_id);
  none.Bind(2, eps);
  int64_t n = none.Step() ? sqlite3_column_int64(none.get(), 0) : 0;
  for (const int64_t k : rest_poses) {
    Stmt s(*impl_, "SELECT count(*) FROM grasps WHERE object_id = ?1 AND epsilon >= ?2 AND rest_pose = ?3");
    s.Bind(1, object_id);
    s.Bind(2, eps);
    s.Bind(3, k);
    n += s.Step() ? sqlite3_column_int64(s.get(), 0) : 0;
  }
  return n;
}

int64_t GraspSummaryReader::CountRtreeBox(const db::Box3& b, int64_t limit) const {
  Stmt s(*impl_,
         "SELECT count(*) FROM (SELECT 1 FROM grasps_coa_rtree WHERE max_x >= ?1 AND min_x <= ?2 "
         "AND max_y >= ?3 AND min_y <= ?4 AND max_z >= ?5 AND min_z <= ?6 LIMIT ?7)");
  s.Bind(7, limit);
  for (int i = 0; i < 3; ++i) {
    s.Bind(1 + 2 * i, b.min[i]);
    s.Bind(2 + 2 * i, b.max[i]);
  }
  return s.Step() ? sqlite3_column_int64(s.get(), 0) : 0;
}

void GraspSummaryReader::ForEach(int64_t object_id, std::optional<double> min_epsilon,
                                 const std::optional<db::Box3>& b, bool use_rtree,
                                 const std::function<void(const GraspSummary&)>& visit) const {
  // Fixed statements; -inf stands for "no epsilon bound" so one statement serves both cases.
  const double eps = min_epsilon ? *min_epsilon : -HUGE_VAL;
  const std::string sql =
      !b ? std::string("SELECT ") + kColumns +
               " FROM grasps AS g WHERE g.object_id = ?7 AND g.epsilon >= ?8 ORDER BY g.id"
      : !use_rtree
          ? std::string("SELECT ") + kColumns +
                " FROM grasps AS g WHERE g.object_id = ?7 AND g.epsilon >= ?8 "
                "AND g.coa_x BETWEEN ?1 AND ?2 AND g.coa_y BETWEEN ?3 AND ?4 AND g.coa_z BETWEEN ?5 AND ?6 "
                "ORDER BY g.id"
          : std::string("SELECT ") + kColumns +
              " FROM grasps_coa_rtree AS r CROSS JOIN grasps AS g ON g.id = r.id "
              "WHERE r.max_x >= ?1 AND r.min_x <= ?2 AND r.max_y >= ?3 AND r.min_y <= ?4 "
              "AND r.max_z >= ?5 AND r.min_z <= ?6 AND g.object_id = ?7 AND g.epsilon >= ?8 "
              "AND g.coa_x BETWEEN ?1 AND ?2 AND g.coa_y BETWEEN ?3 AND ?4 AND g.coa_z BETWEEN ?5 AND ?6 "
              "ORDER BY g.id";
  Stmt s(*impl_, sql.c_str());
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
  GraspSummary g;
  sqlite3_stmt* st = s.get();
  while (s.Step()) {
    g.id = sqlite3_column_int64(st, 0);
    g.attempt = sqlite3_column_int64(st, 1);
    g.X_OC.x = sqlite3_column_double(st, 2);
    g.X_OC.y = sqlite3_column_double(st, 3);
    g.X_OC.z = sqlite3_column_double(st, 4);
    g.X_OC.qw = sqlite3_column_double(st, 5);
    g.X_OC.qx = sqlite3_column_double(st, 6);
    g.X_OC.qy = sqlite3_column_double(st, 7);
    g.X_OC.qz = sqlite3_column_double(st, 8);
    g.epsilon = sqlite3_column_double(st, 9);
    g.manip_left = sqlite3_column_double(st, 10);
    g.manip_right = sqlite3_column_double(st, 11);
    g.cluster_volume = sqlite3_column_double(st, 12);
    ParseExtents(reinterpret_cast<const char*>(sqlite3_column_text(st, 13)), g.id, impl_->path,
                 &g.cluster_extents);
    g.rest_pose.reset();
    if (sqlite3_column_type(st, 14) != SQLITE_NULL) g.rest_pose = sqlite3_column_int64(st, 14);
    visit(g);
  }
}

}  // namespace bigrasp::query::detail
