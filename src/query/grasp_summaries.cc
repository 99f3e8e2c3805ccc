#include "query/grasp_summaries.h"

namespace bigrasp::query::detail {

GraspSummaryReader::GraspSummaryReader(const db::GraspDb& db) : db_(&db) {}

GraspSummaryReader::~GraspSummaryReader() = default;

int64_t GraspSummaryReader::CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon) const {
  return db_->CountObjectGrasps(object_id, min_epsilon);
}

int64_t GraspSummaryReader::CountObjectGrasps(int64_t object_id, std::optional<double> min_epsilon,
                                              const std::vector<int64_t>& rest_poses) const {
  return db_->CountObjectGrasps(object_id, min_epsilon, rest_poses);
}

int64_t GraspSummaryReader::CountRtreeBox(int64_t object_id, const db::Box3& box_O, int64_t limit) const {
  return db_->CountCoaRtreeBox(object_id, box_O, limit);
}

void GraspSummaryReader::ForEach(int64_t object_id, std::optional<double> min_epsilon,
                                 const std::optional<db::Box3>& box_O, bool use_rtree,
                                 const std::function<void(const GraspSummary&)>& visit) const {
  db_->ForEachSummary(object_id, min_epsilon, box_O, use_rtree, visit);
}

}  // namespace bigrasp::query::detail
