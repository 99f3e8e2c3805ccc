// GraspDb::Verify(): the full check of a database file, one line per problem. Each check runs on its
// own (an SQLite error such as corruption becomes a problem line) and reports at most
// kMaxProblemsPerCheck lines: PRAGMA integrity_check, the schema's application_id and user_version,
// object statuses, foreign_key_check, rtreecheck, per grasp the stored values (finite numbers, unit
// quaternions, joints and cluster_extents JSON, lo <= hi, cluster_volume > 0), the contacts, and the
// R*Tree rows against p_OC.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/grasp_db_internal.h"
#include "db/grasp_db_schema.h"  // generated from schemas/grasp_db.sql
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Cat;
using detail::Conn;
using detail::Json;
using detail::kApplicationId;
using detail::kFirstPoseColumn;
using detail::kGraspColumns;
using detail::kJointsColumn;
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
      problems.push_back(Cat("schema: application_id ", a.Int(0), ", user_version ",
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
          problems.push_back(Cat("object ", s.Int(0), ": status '", status, "' without a reason"));
      } catch (const Error&) {
        problems.push_back(Cat("object ", s.Int(0), ": unknown status '", status, "'"));
      }
    }
  });
  check("foreign_key_check", [&] {
    Stmt s(c, "PRAGMA foreign_key_check");
    while (s.Step()) {
      problems.push_back(Cat("foreign_key_check: ", s.Text(0), " row ", s.Int(1),
                                        " refers to a missing ", s.Text(2), " row"));
    }
  });
  check("rtreecheck", [&] {
    Stmt s(c, "SELECT rtreecheck('grasps_coa_rtree')");
    if (s.Step() && s.Text(0) != "ok") problems.push_back("rtreecheck: " + s.Text(0));
  });
  check("grasps", [&] {
    const size_t start = problems.size();
    Stmt s(c, (std::string("SELECT ") + kGraspColumns + " FROM grasps ORDER BY id").c_str());
    auto bad = [&](int64_t id, const auto&... what) {
      if (limited(start)) problems.push_back(Cat("grasp ", id, ": ", what...));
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
      const Json joints = Json::parse(s.Text(kJointsColumn), nullptr, false);
      if (!joints.is_object()) {
        bad(id, "joints is not a JSON object");
      } else {
        for (const auto& [name, v] : joints.items()) {
          if (!v.is_number() || !std::isfinite(v.get<double>())) bad(id, "joint '", name, "' is not a finite number");
        }
      }
      const Json ext = Json::parse(s.Text(31), nullptr, false);
      if (!ext.is_array() || ext.size() != kClusterExtents) {
        bad(id, "cluster_extents is not a JSON array of 12 numbers");
      } else {
        bool ok = true;
        for (const auto& v : ext) ok = ok && v.is_number() && std::isfinite(v.get<double>());
        if (!ok) {
          bad(id, "cluster_extents has a non-number");
        } else {
          for (int k = 0; k < kClusterExtents; k += 2) {
            if (ext[k].get<double>() > ext[k + 1].get<double>()) {
              bad(id, "cluster_extents[", k, "] > cluster_extents[", k + 1, "] (lo > hi)");
            }
          }
        }
      }
    }
  });
  check("contacts", [&] {
    const size_t start = problems.size();
    Stmt none(c,
              "SELECT g.id FROM grasps AS g WHERE NOT EXISTS "
              "(SELECT 1 FROM contacts AS c WHERE c.grasp_id = g.id) ORDER BY g.id");
    while (none.Step() && limited(start)) {
      problems.push_back(Cat("grasp ", none.Int(0), ": no contacts"));
    }
    Stmt s(c, "SELECT rowid, grasp_id, hand, px, py, pz, nx, ny, nz FROM contacts ORDER BY rowid");
    while (s.Step() && limited(start)) {
      const std::string where = Cat("contact ", s.Int(0), " of grasp ", s.Int(1), ": ");
      const std::string hand = s.Text(2);
      if (hand != "L" && hand != "R") problems.push_back(where + "hand '" + hand + "' is not L or R");
      bool finite = true;
      for (int col = 3; col < 9; ++col) finite = finite && s.IsNumber(col) && std::isfinite(s.Double(col));
      if (!finite) {
        problems.push_back(where + "non-finite point or normal");
      } else if (!UnitLength(s.Double(6), s.Double(7), s.Double(8))) {
        problems.push_back(where + "normal is not unit");
      }
    }
  });
  check("rtree", [&] {
    const size_t start = problems.size();
    Stmt s(c,
           "SELECT g.id, r.id IS NULL FROM grasps AS g LEFT JOIN grasps_coa_rtree AS r ON r.id = g.id "
           "WHERE r.id IS NULL OR NOT (r.min_x <= g.coa_x AND g.coa_x <= r.max_x AND "
           "r.min_y <= g.coa_y AND g.coa_y <= r.max_y AND r.min_z <= g.coa_z AND g.coa_z <= r.max_z) "
           "ORDER BY g.id");
    while (s.Step() && limited(start)) {
      problems.push_back(Cat("grasp ", s.Int(0), ": ",
                                        s.Int(1) ? "no R*Tree row" : "R*Tree box does not contain p_OC"));
    }
    Stmt o(c,
           "SELECT r.id FROM grasps_coa_rtree AS r LEFT JOIN grasps AS g ON g.id = r.id "
           "WHERE g.id IS NULL ORDER BY r.id");
    while (o.Step() && limited(start)) {
      problems.push_back(Cat("R*Tree row ", o.Int(0), ": no such grasp"));
    }
  });
  return problems;
}

}  // namespace bigrasp::db
