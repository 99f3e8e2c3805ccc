// GraspDb::ReadColumns: the grasps of a selection as columns (db/grasp_db.h, GraspColumns) for bulk
// consumers such as the Python module: one statement, one pass, the joints blob copied as it is
// stored (float64 in the robot's joint order), contacts decoded into flat arrays, the physics verdict
// joined in. Every number is checked finite as on the record read path (a damaged row fails the read
// naming the grasp).
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::FiniteColumn;
using detail::GetF64;
using detail::kContactBytes;
using detail::kContactsColumn;
using detail::kExtentsBytes;
using detail::kExtentsColumn;
using detail::kFirstPoseColumn;
using detail::kGraspColumns;
using detail::kJointsColumn;
using detail::kPoseColumnNames;
using detail::OpScope;
using detail::RobotNames;
using detail::Stmt;

namespace {

// Row-major 4 x 4 of the pose (rotation from the normalised quaternion, as PoseRecord::ToPose).
void PutMatrix(const PoseRecord& p, double* out) {
  const Pose X = p.ToPose();
  const Mat3 R = X.linear();
  const Vec3 t = X.translation();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[4 * r + c] = R(r, c);
    out[4 * r + 3] = t[r];
  }
  out[12] = out[13] = out[14] = 0.0;
  out[15] = 1.0;
}

// Columns after kGraspColumns' 38: the physics verdict (NULL without one).
constexpr int kHoldsColumn = 38, kSlipMColumn = 39, kSlipRadColumn = 40;

}  // namespace

GraspColumns GraspDb::ReadColumns(const ColumnFilter& f) const {
  detail::Conn& c = impl_->c;
  OpScope op(c, "read grasps from");
  GraspColumns out;
  ReadSnapshot([&] {
    if (f.holds) {
      // As the query's --holds: a filter on verdicts that do not exist is a mistake, not "none hold".
      Stmt n(c, f.object_id ? "SELECT count(*) FROM physics AS p JOIN grasps AS g ON g.id = p.grasp_id "
                              "WHERE p.protocol = ? AND g.object_id = ?"
                            : "SELECT count(*) FROM physics WHERE protocol = ?");
      n.Bind(1, f.protocol);
      if (f.object_id) n.Bind(2, *f.object_id);
      n.Step();
      if (n.Int(0) == 0)
        c.Throw(StrCat(f.object_id ? StrCat("object ", *f.object_id, " has") : std::string("no grasp has"),
                       f.object_id ? " no physics verdict" : " a physics verdict", " under protocol '", f.protocol,
                       "' (run 'bigrasp validate ", c.path, " --robot PROFILE' first)"));
    }
    size_t reserve_rows = 0;
    std::string sql = std::string("SELECT ") + kGraspColumns +
                      ", p.holds, p.slip_m, p.slip_rad FROM grasps LEFT JOIN physics AS p "
                      "ON p.grasp_id = grasps.id AND p.protocol = ? WHERE 1";
    if (f.object_id) sql += " AND object_id = ?";
    if (f.run_id) sql += " AND run_id = ?";
    if (f.min_epsilon) sql += " AND epsilon >= ?";
    if (f.holds) sql += *f.holds ? " AND p.holds = 1" : " AND p.holds = 0";
    sql += " ORDER BY run_id, object_id, attempt";
    // Reserve the per-grasp columns (a count over the same filter, index only without holds): the
    // arrays of 1 M grasps are ~1 GB, and growing them by doubling would copy and hold twice that.
    {
      std::string count_sql = "SELECT count(*) FROM grasps" + std::string(f.holds ? " LEFT JOIN physics AS p "
                              "ON p.grasp_id = grasps.id AND p.protocol = ?" : "") + " WHERE 1";
      if (f.object_id) count_sql += " AND object_id = ?";
      if (f.run_id) count_sql += " AND run_id = ?";
      if (f.min_epsilon) count_sql += " AND epsilon >= ?";
      if (f.holds) count_sql += *f.holds ? " AND p.holds = 1" : " AND p.holds = 0";
      Stmt n(c, count_sql.c_str());
      int k = 1;
      if (f.holds) n.Bind(k++, f.protocol);
      if (f.object_id) n.Bind(k++, *f.object_id);
      if (f.run_id) n.Bind(k++, *f.run_id);
      if (f.min_epsilon) n.Bind(k++, *f.min_epsilon);
      n.Step();
      const size_t rows = static_cast<size_t>(n.Int(0));
      for (auto* v : {&out.id, &out.run_id, &out.object_id, &out.attempt, &out.left_candidate, &out.right_candidate,
                      &out.rest_pose})
        v->reserve(rows);
      for (auto* v : {&out.epsilon, &out.gws_volume, &out.manip_left, &out.manip_right, &out.cluster_volume,
                      &out.slip_m, &out.slip_rad})
        v->reserve(rows);
      for (auto* v : {&out.X_OL, &out.X_OR, &out.X_OC}) v->reserve(16 * rows);
      out.cluster_extents.reserve(kClusterExtents * rows);
      for (auto* v : {&out.left_kind, &out.right_kind, &out.holds}) v->reserve(rows);
      reserve_rows = rows;
    }
    // The select list names the grasps columns unqualified: "id" is grasps.id (physics has none).
    Stmt s(c, sql.c_str());
    int i = 1;
    s.Bind(i++, f.protocol);
    if (f.object_id) s.Bind(i++, *f.object_id);
    if (f.run_id) s.Bind(i++, *f.run_id);
    if (f.min_epsilon) s.Bind(i++, *f.min_epsilon);

    int64_t order_robot = 0;  // the robot whose joint order the columns have
    size_t nj = 0;
    // Per robot: its contact link index -> index into out.contact_links.
    std::unordered_map<int64_t, std::vector<int32_t>> link_map;
    std::unordered_map<std::string, int32_t> link_index;
    while (s.Step()) {
      const int64_t id = s.Int(0);
      auto damaged = [&](const auto&... what) {
        c.Throw(StrCat("grasp ", id, ": ", what..., " (run 'bigrasp db verify ", c.path, "')"));
      };
      const int64_t run = s.Int(1);
      const int64_t robot = impl_->RobotOfRun(run);
      if (robot == 0) damaged("run ", run, " does not exist");
      const size_t joint_bytes = s.BlobSize(kJointsColumn);
      if (order_robot == 0 || robot != order_robot) {
        const RobotNames* names = &impl_->Names(robot, false);
        if (!names->joints || names->joints->size() * 8 != joint_bytes) names = &impl_->Names(robot, true);
        if (!names->joints) damaged("robot ", robot, " has no joint order (robots.joint_names is NULL)");
        if (order_robot == 0) {
          order_robot = robot;
          out.joint_names = *names->joints;
          nj = out.joint_names.size();
          out.joints.reserve(nj * reserve_rows);
        } else if (*names->joints != out.joint_names) {
          c.Throw(StrCat("the selected grasps are of robots ", order_robot, " and ", robot,
                         ", whose joints differ; select one run (run=) or one robot's object"));
        } else {
          order_robot = robot;
        }
      }
      if (!s.IsBlob(kJointsColumn) || joint_bytes != 8 * nj)
        damaged("joints is ", joint_bytes, " bytes; the robot's joint order has ", nj, " joints (8 bytes each)");
      out.id.push_back(id);
      out.run_id.push_back(run);
      out.object_id.push_back(s.Int(2));
      out.attempt.push_back(s.Int(3));
      std::vector<double>* const mats[] = {&out.X_OL, &out.X_OR, &out.X_OC};
      for (int p = 0; p < 3; ++p) {
        double v[7];
        for (int k = 0; k < 7; ++k)
          v[k] = FiniteColumn(c, s, kFirstPoseColumn + 7 * p + k, id, kPoseColumnNames[7 * p + k]);
        const size_t at = mats[p]->size();
        mats[p]->resize(at + 16);
        PutMatrix(PoseRecord{v[0], v[1], v[2], v[3], v[4], v[5], v[6]}, mats[p]->data() + at);
      }
      const unsigned char* jp = s.BlobData(kJointsColumn);
      for (size_t k = 0; k < nj; ++k) {
        const double v = GetF64(jp + 8 * k);
        if (!std::isfinite(v)) damaged("joint '", out.joint_names[k], "' is ", v, ", not a finite number");
        out.joints.push_back(v);
      }
      out.epsilon.push_back(FiniteColumn(c, s, 26, id, "epsilon"));
      out.gws_volume.push_back(FiniteColumn(c, s, 27, id, "gws_volume"));
      out.manip_left.push_back(FiniteColumn(c, s, 28, id, "manip_left"));
      out.manip_right.push_back(FiniteColumn(c, s, 29, id, "manip_right"));
      out.cluster_volume.push_back(FiniteColumn(c, s, 30, id, "cluster_volume"));
      if (!s.IsBlob(kExtentsColumn) || s.BlobSize(kExtentsColumn) != kExtentsBytes)
        damaged("cluster_extents is not a blob of 12 float64");
      const unsigned char* ep = s.BlobData(kExtentsColumn);
      for (int k = 0; k < kClusterExtents; ++k) {
        const double v = GetF64(ep + 8 * k);
        if (!std::isfinite(v)) damaged("cluster_extents[", k, "] is not a finite number");
        out.cluster_extents.push_back(v);
      }
      out.left_candidate.push_back(s.OptInt(32).value_or(-1));
      out.right_candidate.push_back(s.OptInt(33).value_or(-1));
      out.left_kind.push_back(CandidateKindFromName(s.Text(34)) == CandidateKind::kPalm ? 1 : 0);
      out.right_kind.push_back(CandidateKindFromName(s.Text(35)) == CandidateKind::kPalm ? 1 : 0);
      out.rest_pose.push_back(s.OptInt(36).value_or(-1));
      if (s.IsNull(kHoldsColumn)) {
        out.holds.push_back(-1);
        out.slip_m.push_back(std::numeric_limits<double>::quiet_NaN());
        out.slip_rad.push_back(std::numeric_limits<double>::quiet_NaN());
      } else {
        out.holds.push_back(s.Int(kHoldsColumn) != 0 ? 1 : 0);
        out.slip_m.push_back(s.Double(kSlipMColumn));
        out.slip_rad.push_back(s.Double(kSlipRadColumn));
      }
      if (f.contacts) {
        const size_t bytes = s.BlobSize(kContactsColumn);
        if (!s.IsBlob(kContactsColumn) || bytes % kContactBytes != 0)
          damaged("contacts is ", bytes, " bytes, not a blob of ", kContactBytes, "-byte contacts");
        std::vector<int32_t>& map = link_map[robot];
        const unsigned char* p = s.BlobData(kContactsColumn);
        for (size_t k = 0; k < bytes / kContactBytes; ++k, p += kContactBytes) {
          double v[6];
          const unsigned link = detail::DecodeContact(p, v);
          if (link >= map.size()) {
            const RobotNames* names = &impl_->Names(robot, false);
            if (link >= names->links.size()) names = &impl_->Names(robot, true);
            if (link >= names->links.size())
              damaged("contact ", k, " has link index ", link, "; robot ", robot, " has ", names->links.size(),
                      " contact_links");
            for (size_t l = map.size(); l < names->links.size(); ++l) {
              const auto [it, added] =
                  link_index.emplace(names->links[l], static_cast<int32_t>(out.contact_links.size()));
              if (added) out.contact_links.push_back(names->links[l]);
              map.push_back(it->second);
            }
          }
          if (p[0] != 'L' && p[0] != 'R') damaged("contact ", k, " has hand ", int{p[0]}, ", not L or R");
          for (int e = 0; e < 6; ++e) {
            if (!std::isfinite(v[e])) damaged("contact ", k, " has a non-finite value");
          }
          out.contact_grasp.push_back(out.n);
          out.contact_hand.push_back(p[0]);
          out.contact_link.push_back(map[link]);
          for (int e = 0; e < 3; ++e) out.contact_p_O.push_back(static_cast<float>(v[e]));
          for (int e = 3; e < 6; ++e) out.contact_n_O.push_back(static_cast<float>(v[e]));
        }
      }
      ++out.n;
    }
  });
  return out;
}

}  // namespace bigrasp::db
