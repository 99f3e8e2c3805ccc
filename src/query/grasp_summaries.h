// Private to bigrasp_query: a lean read path for the online query. Reads only the columns the
// reachability predicate and the score need (no contacts, no joints JSON) through its own read-only
// SQLite connection, with the R*Tree box test and the exact p_OC filter in one statement. Fixed SQL,
// every value bound. The database must have been opened by db::GraspDb before (schema checked there);
// this reader checks the schema version again.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"

namespace bigrasp::query::detail {

struct GraspSummary {
  int64_t id = 0, attempt = 0;
  db::PoseRecord X_OC;
  double epsilon = 0, manip_left = 0, manip_right = 0, cluster_volume = 0;
  std::array<double, db::kClusterExtents> cluster_extents{};
  std::optional<int64_t> rest_pose;  ///< grasps.rest_pose (plan --rest); none = planned free
};

class GraspSummaryReader {
 public:
  /// Opens `path` read-only. Throws Error "query '<path>': ..." on failure.
  explicit GraspSummaryReader(const std::string& path);
  ~GraspSummaryReader();
  GraspSummaryReader(const GraspSummaryReader&) = delete;
  GraspSummaryReader& operator=(const GraspSummaryReader&) = delete;

  /// Number of the object's grasps with epsilon >= min_epsilon (if set): index only.
  int64_t CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon) const;
  /// The same count restricted to grasps without a resting pose or with rest_pose in `rest_poses`.
  int64_t CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon,
                            const std::vector<int64_t>& rest_poses) const;
  /// Number of R*Tree entries (grasps of ALL objects) whose p_OC is in the box: R*Tree only.
  /// Entries of the R*Tree (all objects) in the box, counted up to `limit` (the count stops there,
  /// so deciding "fewer than the object's grasps?" costs at most `limit` entries).
  int64_t CountRtreeBox(const db::Box3& box_O, int64_t limit) const;

  /// Grasps of object_id with epsilon >= min_epsilon (if set) and p_OC in box_O (closed; if set),
  /// in ascending id order. use_rtree: the box goes through the R*Tree (cost ~ entries of all objects
  /// in the box); else the object's rows are scanned and tested (cost ~ the object's grasps). Same rows.
  void ForEach(int64_t object_id, std::optional<double> min_epsilon, const std::optional<db::Box3>& box_O,
               bool use_rtree, const std::function<void(const GraspSummary&)>& visit) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp::query::detail
