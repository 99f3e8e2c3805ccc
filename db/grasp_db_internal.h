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
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/error.h"
#include "db/grasp_db.h"
#include "db/sqlite_stmt.h"

namespace bigrasp::db::detail {

using Json = nlohmann::json;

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
    "left_candidate, right_candidate, left_kind, right_kind, rest_pose, contacts";
// Columns of the grasp table (index into kGraspColumns' select list).
inline constexpr int kFirstPoseColumn = 4;
inline constexpr int kJointsColumn = 25;
inline constexpr int kExtentsColumn = 31;
inline constexpr int kContactsColumn = 37;

// ---- blob layouts (schema 4; docs/database.md, "Blob layouts"): little-endian on every host -------
// joints: float64[n] in the robot's joint order; cluster_extents: float64[12]; contacts: per contact
// 27 bytes = hand uint8 ('L' / 'R'), link uint16 (index into robots.contact_links), p_OQ_O float32[3],
// n_O float32[3].
inline constexpr int kExtentsBytes = 8 * 12;
inline constexpr int kContactBytes = 27;
inline constexpr int kContactLinkOffset = 1, kContactPointOffset = 3, kContactNormalOffset = 15;
inline constexpr int kMaxContactLinks = 65536;  // uint16 index

inline void PutF64(unsigned char* p, double v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  for (int k = 0; k < 8; ++k) p[k] = static_cast<unsigned char>(u >> (8 * k));
}
inline double GetF64(const unsigned char* p) {
  uint64_t u = 0;
  for (int k = 0; k < 8; ++k) u |= static_cast<uint64_t>(p[k]) << (8 * k);
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}
inline void PutF32(unsigned char* p, float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  for (int k = 0; k < 4; ++k) p[k] = static_cast<unsigned char>(u >> (8 * k));
}
inline float GetF32(const unsigned char* p) {
  uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u |= static_cast<uint32_t>(p[k]) << (8 * k);
  float v;
  std::memcpy(&v, &u, 4);
  return v;
}
inline void PutU16(unsigned char* p, unsigned v) {
  p[0] = static_cast<unsigned char>(v);
  p[1] = static_cast<unsigned char>(v >> 8);
}
inline unsigned GetU16(const unsigned char* p) { return unsigned{p[0]} | (unsigned{p[1]} << 8); }

// The cluster extents as their 96-byte blob.
inline void EncodeExtents(const std::array<double, kClusterExtents>& e, unsigned char* out) {
  for (int k = 0; k < kClusterExtents; ++k) PutF64(out + 8 * k, e[k]);
}

// One contact's 27 bytes: hand, link index, then v = (p_OQ_O, n_O) rounded to float32.
inline void EncodeContact(unsigned char hand, unsigned link, const double v[6], unsigned char* rec) {
  rec[0] = hand;
  PutU16(rec + kContactLinkOffset, link);
  for (int k = 0; k < 6; ++k) PutF32(rec + kContactPointOffset + 4 * k, static_cast<float>(v[k]));
}
// Its inverse: the link index and v = (p_OQ_O, n_O); the hand is rec[0].
inline unsigned DecodeContact(const unsigned char* rec, double v[6]) {
  for (int k = 0; k < 6; ++k) v[k] = GetF32(rec + kContactPointOffset + 4 * k);
  return GetU16(rec + kContactLinkOffset);
}

// A stored number of grasp `id` (column `col` of s, named `column`) that the read paths use: a
// finite double, else Error "<op> '<db>': grasp <id>: <column> is <value>, not a finite number
// (run 'bigrasp db verify <db>')". SQLite stores a NaN as NULL, reads 1e999 back as inf, and keeps
// text such as 'nan' as text in a REAL column; none of them may reach a result.
inline double FiniteColumn(const Conn& c, const Stmt& s, int col, int64_t id, const char* column) {
  std::string value;
  if (s.IsNumber(col)) {
    const double v = s.Double(col);
    if (std::isfinite(v)) return v;
    value = StrCat(v);
  } else if (s.IsNull(col)) {
    value = "NULL";
  } else {
    const std::string text = s.Text(col);
    value = "'" + text.substr(0, 32) + (text.size() > 32 ? "...'" : "'");
  }
  c.Throw(StrCat("grasp ", id, ": ", column, " is ", value, ", not a finite number (run 'bigrasp db verify ", c.path,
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

// The schema migrations run by GraspDb::Open (grasp_db_migrate.cc): from the file's version (1, 2
// or 3) to the current one, every step in ONE transaction; a no-op if another process migrated first.
void MigrateToCurrent(Conn& c);

// The joint and link names of a robot (robots.joint_names, robots.contact_links) as GraspDb::Impl
// caches them. Both only ever grow (joint_names is set once, contact_links appended to), so an entry
// read from a committed file stays valid; what a rolled-back transaction added is forgotten
// (GraspDb::Impl::ForgetNames).
struct RobotNames {
  std::optional<std::vector<std::string>> joints;  // none = not set yet (no grasp stored)
  std::vector<std::string> links;
  std::unordered_map<std::string, int> link_index;
};
// Reads the names of robot `robot_id` from the robots row into *out; false if there is no such robot.
// Throws Error naming the robot if a column is not a JSON array of strings.
bool LoadRobotNames(const Conn& c, int64_t robot_id, RobotNames* out);

// The Center of Arms R*Tree (schema 7, grasp_db_coa.cc): one box per group of up to kCoaGroupSize
// grasps of one object (its fourth dimension); the group's ids as ascending decimal text, ',' between.
inline constexpr int kCoaGroupSize = 32;
struct CoaEntry {
  int64_t id = 0, object_id = 0;
  double x = 0, y = 0, z = 0;  // p_OC
};
// Writes the groups of `entries` (any order): per object, its grasps split at the median p_OC of
// the longest side of their box until a part has at most kCoaGroupSize (16..32 per group; ties by
// id). `insert` is CoaGroupInsertSql() prepared on the connection.
void InsertCoaGroups(Stmt& insert, const std::vector<CoaEntry>& entries);
const char* CoaGroupInsertSql();
// Appends the ids of a group's `ids` text to *out; false if it is not a non-empty list of decimal
// ids separated by ','.
bool ParseCoaIds(const char* text, std::vector<int64_t>* out);
// The ids in the groups of `object_id` whose box meets `box`, sorted, as runs [first, last] of
// consecutive ids: every grasp of the object with p_OC in the box is in one.
std::vector<std::pair<int64_t, int64_t>> CoaRuns(const Conn& c, int64_t object_id, const Box3& box);

}  // namespace bigrasp::db::detail

namespace bigrasp::db {

struct GraspDb::Impl {
  detail::Conn c;
  bool read_only = false;
  int version_at_open = 0;
  // Caches of grasp_db_grasps.cc: the robot of a run, the names of a robot, the prepared insert
  // statement and its blob buffers (bound SQLITE_STATIC: they live until the statement ran).
  mutable std::unordered_map<int64_t, int64_t> run_robot;
  mutable std::unordered_map<int64_t, detail::RobotNames> robot_names;
  std::unique_ptr<detail::Stmt> insert_grasp, insert_rtree;
  std::vector<unsigned char> joints_buf, extents_buf, contacts_buf;
  ~Impl() {
    insert_grasp.reset();
    insert_rtree.reset();
    if (c.db) sqlite3_close_v2(c.db);
  }
  // One row of `SELECT kGraspColumns`, joints and contacts decoded (grasp_db_grasps.cc).
  GraspRecord ReadGraspRow(const detail::Stmt& s) const;
  // The robot of run `run_id` (runs.robot_id), 0 if there is no such run.
  int64_t RobotOfRun(int64_t run_id) const;
  // The cached names of a robot; `reload` re-reads them from the file first (a name not cached may
  // have been added by another connection). Throws Error if there is no such robot.
  detail::RobotNames& Names(int64_t robot_id, bool reload) const;
  // Drops the name caches (after a rollback: they may hold names the file no longer has).
  void ForgetNames() const {
    robot_names.clear();
    run_robot.clear();
  }
  void RequireWritable() const {
    if (read_only) c.Throw("database opened read-only");
  }
};

}  // namespace bigrasp::db
