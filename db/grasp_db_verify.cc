// GraspDb::Verify(): the full check of a database file, one line per problem. Each check runs on its
// own (an SQLite error such as corruption becomes a problem line) and reports at most
// kMaxProblemsPerCheck lines: PRAGMA integrity_check, the schema's application_id and user_version,
// object statuses, foreign_key_check, rtreecheck, per grasp the stored values (finite numbers, unit
// quaternions, the joints blob against its robot's joint order, the cluster_extents blob with
// lo <= hi, cluster_volume > 0), its contacts blob (at least one contact, hand L/R, link index in the
// robot's contact_links, finite values, unit normals), and the R*Tree's groups against p_OC (every
// grasp in a group of its object whose box contains it).
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/grasp_db_schema.h"  // generated from schemas/grasp_db.sql
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Conn;
using detail::Json;
using detail::kApplicationId;
using detail::kFirstPoseColumn;
using detail::kGraspColumns;
using detail::kContactBytes;
using detail::kContactsColumn;
using detail::kExtentsBytes;
using detail::kExtentsColumn;
using detail::kJointsColumn;
using detail::RobotNames;
using detail::OpScope;
using detail::Stmt;
using detail::UnitLength;

namespace {

constexpr int kMaxProblemsPerCheck = 100;

const char* const kNumberColumnNames[] = {
    "left_x",  "left_y",  "left_z",  "left_qw",  "left_qx",  "left_qy",  "left_qz",
    "right_x", "right_y", "right_z", "right_qw", "right_qx", "right_qy", "right_qz",
    "coa_x",   "coa_y",   "coa_z",   "coa_qw",   "coa_qx",   "coa_qy",   "coa_qz"};

}  // namespace

std::vector<std::string> GraspDb::Verify() const {
  Conn& c = impl_->c;
  OpScope op(c, "verify");
  std::vector<std::string> problems;
  // Each check runs on its own; an SQLite error (e.g. corruption) becomes a problem line.
  auto check = [&](const char* name, const std::function<void()>& body) {
    try {
      body();
    } catch (const Error& e) {
      problems.push_back(std::string(name) + ": " + e.what());
    }
  };
  auto limited = [&](size_t start) { return problems.size() - start < kMaxProblemsPerCheck; };
  check("integrity_check", [&] {
    Stmt s(c, "PRAGMA integrity_check");
    while (s.Step()) {
      if (s.Text(0) != "ok") problems.push_back("integrity_check: " + s.Text(0));
    }
  });
  check("schema", [&] {
    Stmt a(c, "PRAGMA application_id");
    a.Step();
    Stmt v(c, "PRAGMA user_version");
    v.Step();
    if (a.Int(0) != kApplicationId || v.Int(0) != kGraspDbSchemaVersion) {
      problems.push_back(StrCat("schema: application_id ", a.Int(0), ", user_version ",
                                        v.Int(0), "; expected ", kApplicationId, ", ",
                                        kGraspDbSchemaVersion));
    }
  });
  check("objects", [&] {
    const size_t start = problems.size();
    Stmt s(c, "SELECT id, status, error FROM objects ORDER BY id");
    while (s.Step() && limited(start)) {
      const std::string status = s.Text(1);
      try {
        const ObjectStatus st = ObjectStatusFromName(status);
        if ((st == ObjectStatus::kFailed || st == ObjectStatus::kExhausted) && s.Text(2).empty())
          problems.push_back(StrCat("object ", s.Int(0), ": status '", status, "' without a reason"));
      } catch (const Error&) {
        problems.push_back(StrCat("object ", s.Int(0), ": unknown status '", status, "'"));
      }
    }
  });
  check("foreign_key_check", [&] {
    Stmt s(c, "PRAGMA foreign_key_check");
    while (s.Step()) {
      problems.push_back(StrCat("foreign_key_check: ", s.Text(0), " row ", s.Int(1),
                                        " refers to a missing ", s.Text(2), " row"));
    }
  });
  check("rtreecheck", [&] {
    Stmt s(c, "SELECT rtreecheck('grasps_coa_rtree')");
    if (s.Step() && s.Text(0) != "ok") problems.push_back("rtreecheck: " + s.Text(0));
  });
  check("grasps", [&] {
    const size_t start = problems.size();
    std::unordered_map<int64_t, int64_t> run_robot;
    std::unordered_map<int64_t, RobotNames> robots;
    {
      Stmt runs(c, "SELECT id, robot_id FROM runs");
      while (runs.Step()) run_robot[runs.Int(0)] = runs.Int(1);
      Stmt ids(c, "SELECT id FROM robots");
      while (ids.Step()) {
        RobotNames n;
        try {
          if (detail::LoadRobotNames(c, ids.Int(0), &n)) robots[ids.Int(0)] = std::move(n);
        } catch (const Error& e) {
          problems.push_back(e.what());
        }
      }
    }
    Stmt s(c, (std::string("SELECT ") + kGraspColumns + " FROM grasps ORDER BY id").c_str());
    auto bad = [&](int64_t id, const auto&... what) {
      if (limited(start)) problems.push_back(StrCat("grasp ", id, ": ", what...));
    };
    while (s.Step()) {
      const int64_t id = s.Int(0);
      bool numbers_ok = true;
      for (int k = 0; k < 21; ++k) {
        const int col = kFirstPoseColumn + k;
        if (!s.IsNumber(col) || !std::isfinite(s.Double(col))) {
          bad(id, kNumberColumnNames[k], " is not a finite number");
          numbers_ok = false;
        }
      }
      const char* const value_names[] = {"epsilon", "gws_volume", "manip_left", "manip_right",
                                         "cluster_volume"};
      for (int k = 0; k < 5; ++k) {
        const int col = kJointsColumn + 1 + k;
        if (!s.IsNumber(col) || !std::isfinite(s.Double(col))) {
          bad(id, value_names[k], " is not a finite number");
        }
      }
      if (!(s.Double(30) > 0)) bad(id, "cluster_volume ", s.Double(30), " is not > 0");
      if (numbers_ok) {
        const char* const quat_names[] = {"left", "right", "coa"};
        for (int p = 0; p < 3; ++p) {
          const int col = kFirstPoseColumn + 7 * p + 3;
          if (!UnitLength(s.Double(col), s.Double(col + 1), s.Double(col + 2), s.Double(col + 3))) {
            bad(id, quat_names[p], " quaternion is not unit");
          }
        }
      }
      // The blobs, decoded with the names of the grasp's robot (runs.robot_id).
      const RobotNames* names = nullptr;
      {
        const auto run = run_robot.find(s.Int(1));
        const auto robot = run == run_robot.end() ? robots.end() : robots.find(run->second);
        if (robot != robots.end()) names = &robot->second;
      }
      if (!names) {
        bad(id, "its run ", s.Int(1), " or that run's robot does not exist; joints and contacts cannot be decoded");
      }
      const size_t jbytes = s.BlobSize(kJointsColumn);
      if (!s.IsBlob(kJointsColumn) || jbytes % 8 != 0) {
        bad(id, "joints is not a blob of float64");
      } else if (names && !names->joints) {
        bad(id, "its robot has no joint order (robots.joint_names is NULL)");
      } else if (names && jbytes / 8 != names->joints->size()) {
        bad(id, "joints holds ", jbytes / 8, " values; its robot's joint order has ", names->joints->size());
      } else if (names) {
        const unsigned char* p = s.BlobData(kJointsColumn);
        for (size_t k = 0; k < jbytes / 8; ++k) {
          const double v = detail::GetF64(p + 8 * k);
          if (!std::isfinite(v)) bad(id, "joint '", (*names->joints)[k], "' is not a finite number (", v, ")");
        }
      }
      if (!s.IsBlob(kExtentsColumn) || s.BlobSize(kExtentsColumn) != static_cast<size_t>(kExtentsBytes)) {
        bad(id, "cluster_extents is not a blob of 12 float64");
      } else {
        const unsigned char* p = s.BlobData(kExtentsColumn);
        double ext[kClusterExtents];
        bool ok = true;
        for (int k = 0; k < kClusterExtents; ++k) {
          ext[k] = detail::GetF64(p + 8 * k);
          ok = ok && std::isfinite(ext[k]);
        }
        if (!ok) {
          bad(id, "cluster_extents has a non-finite number");
        } else {
          for (int k = 0; k < kClusterExtents; k += 2) {
            if (ext[k] > ext[k + 1]) {
              bad(id, "cluster_extents[", k, "] > cluster_extents[", k + 1, "] (lo > hi)");
            }
          }
        }
      }
      const size_t cbytes = s.BlobSize(kContactsColumn);
      if (!s.IsBlob(kContactsColumn) || cbytes % kContactBytes != 0) {
        bad(id, "contacts is not a blob of ", kContactBytes, "-byte contacts");
      } else if (cbytes == 0) {
        bad(id, "no contacts");
      } else {
        const unsigned char* p = s.BlobData(kContactsColumn);
        for (size_t i = 0; i < cbytes / kContactBytes; ++i, p += kContactBytes) {
          const std::string where = StrCat("contact ", i, ": ");
          if (p[0] != 'L' && p[0] != 'R') bad(id, where, "hand byte ", int{p[0]}, " is not 'L' or 'R'");
          double v[6];
          const unsigned link = detail::DecodeContact(p, v);
          if (names && link >= names->links.size())
            bad(id, where, "link index ", link, " is not in its robot's contact_links (", names->links.size(), ")");
          bool finite = true;
          for (int k = 0; k < 6; ++k) finite = finite && std::isfinite(v[k]);
          if (!finite) {
            bad(id, where, "non-finite point or normal");
          } else if (!UnitLength(v[3], v[4], v[5])) {
            bad(id, where, "normal is not unit");
          }
        }
      }
    }
  });
  check("rtree", [&] {
    // Every grasp is covered: in a group of its object whose box holds its p_OC (the readers'
    // guarantee, grasp_db_coa.cc); every group has a valid id list, an existing object and an object
    // range (the fourth dimension) holding it. The
    // (grasp id, group) pairs in memory, sorted by id (one pass over each table).
    const size_t start = problems.size();
    struct Group {
      int64_t object;
      double lo[3], hi[3];
    };
    std::vector<Group> groups;
    std::vector<std::pair<int64_t, size_t>> member;  // (grasp id, index into groups)
    std::vector<int64_t> ids;
    Stmt r(c,
           "SELECT id, ids, object_id, min_x, max_x, min_y, max_y, min_z, max_z, typeof(object_id) = 'integer', "
           "object_id IN (SELECT id FROM objects), typeof(ids) = 'text', "
           "min_object <= object_id AND object_id <= max_object, min_object, max_object FROM grasps_coa_rtree");
    while (r.Step()) {
      ids.clear();
      if (!r.Int(9) || !r.Int(11) || !detail::ParseCoaIds(reinterpret_cast<const char*>(sqlite3_column_text(r.raw(), 1)), &ids)) {
        if (limited(start)) problems.push_back(StrCat("R*Tree row ", r.Int(0), ": no valid object and id list"));
        continue;
      }
      if (!r.Int(10) && limited(start)) {
        problems.push_back(StrCat("R*Tree row ", r.Int(0), ": object ", r.Int(2), " does not exist"));
      }
      if (!r.Int(12)) {  // a query for the object does not find this row: it covers nothing
        if (limited(start))
          problems.push_back(StrCat("R*Tree row ", r.Int(0), ": object range ", r.Double(13), "..", r.Double(14),
                                    " does not contain object ", r.Int(2)));
        continue;
      }
      groups.push_back({r.Int(2), {r.Double(3), r.Double(5), r.Double(7)}, {r.Double(4), r.Double(6), r.Double(8)}});
      for (const int64_t id : ids) member.emplace_back(id, groups.size() - 1);
    }
    std::sort(member.begin(), member.end());
    Stmt s(c, "SELECT id, object_id, coa_x, coa_y, coa_z FROM grasps ORDER BY id");
    auto m = member.begin();
    while (s.Step() && limited(start)) {
      const int64_t id = s.Int(0), object = s.Int(1);
      const double p[3] = {s.Double(2), s.Double(3), s.Double(4)};
      bool listed = false, covered = false;
      while (m != member.end() && m->first < id) ++m;
      for (auto k = m; k != member.end() && k->first == id && !covered; ++k) {
        const Group& g = groups[k->second];
        if (g.object != object) continue;
        listed = true;
        covered = g.lo[0] <= p[0] && p[0] <= g.hi[0] && g.lo[1] <= p[1] && p[1] <= g.hi[1] && g.lo[2] <= p[2] &&
                  p[2] <= g.hi[2];
      }
      if (!covered) {
        problems.push_back(StrCat("grasp ", id, ": ", listed ? "R*Tree box does not contain p_OC" : "no R*Tree row"));
      }
    }
  });
  return problems;
}

}  // namespace bigrasp::db
