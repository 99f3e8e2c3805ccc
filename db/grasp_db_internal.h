// Private to bigrasp_db: what the files implementing GraspDb share. GraspDb (db/grasp_db.h) is one
// class implemented along its jobs: grasp_db.cc (connection: open, schema creation and checks,
// transactions), grasp_db_migrate.cc (in-place schema migrations), grasp_db_catalog.cc (robots,
// objects, runs, run counters, resting poses), grasp_db_grasps.cc (grasp rows: validate, insert,
// read, count, box query), grasp_db_summaries.cc (the online query's lean read path),
// grasp_db_inspect.cc (Info, FormatInfo), grasp_db_verify.cc (Verify) and grasp_db_export.cc
// (Export). This header holds the connection state (GraspDb::Impl), the grasp column list and the
// small helpers more than one of them uses. Not installed; not included by public headers.
#pragma once

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db::detail {

using Json = nlohmann::json;

template <typename... Args>
std::string Cat(const Args&... args) {
  return bigrasp::detail::Concat(args...);
}

inline constexpr int64_t kApplicationId = 0x42475250;  // "BGRP", schemas/grasp_db.sql
// |q| may differ from 1 by this much: quaternions come from normalised Eigen rotations (error ~1e-16);
// 1e-6 flags real damage (a field overwritten, a non-rotation) without tripping on rounding.
inline constexpr double kUnitTolerance = 1e-6;

inline std::string DumpJson(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

inline bool UnitLength(double a, double b, double c, double d = 0) {
  return std::abs(std::sqrt(a * a + b * b + c * c + d * d) - 1.0) <= kUnitTolerance;
}

// The grasps table's columns in schema order: the select list of every full grasp read.
inline constexpr const char* kGraspColumns =
    "id, run_id, object_id, attempt, "
    "left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
    "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
    "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, "
    "joints, epsilon, gws_volume, manip_left, manip_right, cluster_volume, cluster_extents, "
    "left_candidate, right_candidate, left_kind, right_kind, rest_pose";
// Number columns of the grasp table (index into kGraspColumns' select list) for Verify().
inline constexpr int kFirstPoseColumn = 4;
inline constexpr int kJointsColumn = 25;

// A stored number of grasp `id` (column `col` of s, named `column`) that the read paths use: a
// finite double, else Error "<op> '<db>': grasp <id>: <column> is <value>, not a finite number
// (run 'bigrasp db verify <db>')". SQLite stores a NaN as NULL, reads 1e999 back as inf, and keeps
// text such as 'nan' as text in a REAL column; none of them may reach a result.
inline double FiniteColumn(const Conn& c, const Stmt& s, int col, int64_t id, const char* column) {
  std::string value;
  if (s.IsNumber(col)) {
    const double v = s.Double(col);
    if (std::isfinite(v)) return v;
    value = Cat(v);
  } else if (s.IsNull(col)) {
    value = "NULL";
  } else {
    const std::string text = s.Text(col);
    value = "'" + text.substr(0, 32) + (text.size() > 32 ? "...'" : "'");
  }
  c.Throw(Cat("grasp ", id, ": ", column, " is ", value, ", not a finite number (run 'bigrasp db verify ", c.path,
              "')"));
}

// The grasps table's pose columns in order (the 21 numbers from kFirstPoseColumn).
inline constexpr const char* kPoseColumnNames[] = {
    "left_x",  "left_y",  "left_z",  "left_qw",  "left_qx",  "left_qy",  "left_qz",
    "right_x", "right_y", "right_z", "right_qw", "right_qx", "right_qy", "right_qz",
    "coa_x",   "coa_y",   "coa_z",   "coa_qw",   "coa_qx",   "coa_qy",   "coa_qz"};

inline void ReadPose(const Stmt& s, int col, PoseRecord* p) {
  p->x = s.Double(col + 0);
  p->y = s.Double(col + 1);
  p->z = s.Double(col + 2);
  p->qw = s.Double(col + 3);
  p->qx = s.Double(col + 4);
  p->qy = s.Double(col + 5);
  p->qz = s.Double(col + 6);
}

inline int BindPose(Stmt& s, int i, const PoseRecord& p) {
  s.Bind(i + 0, p.x).Bind(i + 1, p.y).Bind(i + 2, p.z);
  s.Bind(i + 3, p.qw).Bind(i + 4, p.qx).Bind(i + 5, p.qy).Bind(i + 6, p.qz);
  return i + 7;
}

// Schema migrations run by GraspDb::Open (grasp_db_migrate.cc): version 1 -> 2 and 2 -> 3, each in
// one transaction, a no-op if another process migrated first.
void MigrateVersion1(Conn& c);
void MigrateVersion2(Conn& c);

}  // namespace bigrasp::db::detail

namespace bigrasp::db {

struct GraspDb::Impl {
  detail::Conn c;
  bool read_only = false;
  int version_at_open = 0;
  ~Impl() {
    if (c.db) sqlite3_close_v2(c.db);
  }
  // One row of `SELECT kGraspColumns` plus its contacts (grasp_db_grasps.cc).
  GraspRecord ReadGraspRow(const detail::Stmt& s, detail::Stmt& contacts) const;
  void RequireWritable() const {
    if (read_only) c.Throw("database opened read-only");
  }
};

}  // namespace bigrasp::db
