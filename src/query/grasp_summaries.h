// Private to bigrasp_query: the online query's lean read path. Reads only the columns the
// reachability predicate and the score need (no contacts, no joints), with the R*Tree box test
// and the exact p_OC filter in one statement. The reading itself is the db layer's
// (db::GraspDb::ForEachSummary and the counts next to it: fixed SQL, every value bound, one prepared
// statement per call); this class is a thin adapter over an open db::GraspDb's connection (the
// query opens no second connection).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "db/grasp_db.h"
#include "db/records.h"

namespace bigrasp::query::detail {

using GraspSummary = db::GraspSummary;

class GraspSummaryReader {
 public:
  /// Reads through `db`'s connection; `db` must outlive the reader.
  explicit GraspSummaryReader(const db::GraspDb& db);
  ~GraspSummaryReader();
  GraspSummaryReader(const GraspSummaryReader&) = delete;
  GraspSummaryReader& operator=(const GraspSummaryReader&) = delete;

  /// Number of the object's grasps with epsilon >= min_epsilon (if set): index only.
  int64_t CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon) const;
  /// The same count restricted to grasps without a resting pose or with rest_pose in `rest_poses`.
  int64_t CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon,
                            const std::vector<int64_t>& rest_poses) const;
  /// Grasp ids listed by the object's R*Tree groups that meet the box (what the R*Tree path reads
  /// at most), counted up to `limit`.
  int64_t CountRtreeBox(int64_t object_id, const db::Box3& box_O, int64_t limit) const;

  /// Grasps of object_id with epsilon >= min_epsilon (if set) and p_OC in box_O (closed; if set),
  /// in ascending id order. use_rtree: the box goes through the R*Tree (cost ~ the grasps listed by
  /// the object's groups meeting the box); else the object's rows are scanned and tested
  /// (cost ~ the object's grasps). Same rows.
  void ForEach(int64_t object_id, std::optional<double> min_epsilon, const std::optional<db::Box3>& box_O,
               bool use_rtree, const std::function<void(const GraspSummary&)>& visit) const;

 private:
  const db::GraspDb* db_ = nullptr;  // the borrowed database
};

}  // namespace bigrasp::query::detail
