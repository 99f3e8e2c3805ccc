#include "db/grasp_db.h"

#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "core/error.h"
#include "core/version.h"
#include "db/grasp_db_schema.h"  // generated from schemas/grasp_db.sql
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Conn;
using detail::OpScope;
using detail::Stmt;
using Json = nlohmann::json;

namespace {

template <typename... Args>
std::string Cat(const Args&... args) {
  return bigrasp::detail::Concat(args...);
}

constexpr int64_t kApplicationId = 0x42475250;  // "BGRP", schemas/grasp_db.sql
// |q| may differ from 1 by this much: quaternions come from normalised Eigen rotations (error ~1e-16);
// 1e-6 flags real damage (a field overwritten, a non-rotation) without tripping on rounding.
constexpr double kUnitTolerance = 1e-6;
constexpr int kMaxProblemsPerCheck = 100;

bool FileExists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

int64_t FileBytes(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<int64_t>(st.st_size) : 0;
}

std::string DumpJson(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

// Shortest decimal that parses back to the same double (round-trip exact).
std::string Shortest(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

bool UnitLength(double a, double b, double c, double d = 0) {
  return std::abs(std::sqrt(a * a + b * b + c * c + d * d) - 1.0) <= kUnitTolerance;
}

// The 7 columns of a pose, in schema order, for a column prefix.
constexpr const char* kGraspColumns =
    "id, run_id, object_id, attempt, "
    "left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
    "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
    "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, "
    "joints, epsilon, gws_volume, manip_left, manip_right, cluster_volume, cluster_extents, "
    "left_candidate, right_candidate, left_kind, right_kind, rest_pose";
// Number columns of the grasp table (index into kGraspColumns' select list) for Verify().
constexpr int kFirstPoseColumn = 4;
constexpr int kJointsColumn = 25;

const char* const kNumberColumnNames[] = {
    "left_x",  "left_y",  "left_z",  "left_qw",  "left_qx",  "left_qy",  "left_qz",
    "right_x", "right_y", "right_z", "right_qw", "right_qx", "right_qy", "right_qz",
    "coa_x",   "coa_y",   "coa_z",   "coa_qw",   "coa_qx",   "coa_qy",   "coa_qz"};

void ReadPose(const Stmt& s, int col, PoseRecord* p) {
  p->x = s.Double(col + 0);
  p->y = s.Double(col + 1);
  p->z = s.Double(col + 2);
  p->qw = s.Double(col + 3);
  p->qx = s.Double(col + 4);
  p->qy = s.Double(col + 5);
  p->qz = s.Double(col + 6);
}

int BindPose(Stmt& s, int i, const PoseRecord& p) {
  s.Bind(i + 0, p.x).Bind(i + 1, p.y).Bind(i + 2, p.z);
  s.Bind(i + 3, p.qw).Bind(i + 4, p.qx).Bind(i + 5, p.qy).Bind(i + 6, p.qz);
  return i + 7;
}

Json PoseJson(const PoseRecord& p) {
  return Json{{"x", p.x}, {"y", p.y}, {"z", p.z}, {"qw", p.qw}, {"qx", p.qx}, {"qy", p.qy}, {"qz", p.qz}};
}

Json GraspJson(const GraspRecord& g) {
  Json contacts = Json::array();
  for (const auto& c : g.contacts) {
    contacts.push_back({{"hand", std::string(1, c.hand)},
                        {"link", c.link},
                        {"p", {c.p_OQ_O.x(), c.p_OQ_O.y(), c.p_OQ_O.z()}},
                        {"n", {c.n_O.x(), c.n_O.y(), c.n_O.z()}}});
  }
  Json j{{"id", g.id},
         {"run_id", g.run_id},
         {"object_id", g.object_id},
         {"attempt", g.attempt},
         {"left", PoseJson(g.X_OL)},
         {"right", PoseJson(g.X_OR)},
         {"coa", PoseJson(g.X_OC)},
         {"joints", g.joints},
         {"epsilon", g.epsilon},
         {"gws_volume", g.gws_volume},
         {"manip_left", g.manip_left},
         {"manip_right", g.manip_right},
         {"cluster_volume", g.cluster_volume},
         {"cluster_extents", g.cluster_extents},
         {"left_candidate", g.left_candidate ? Json(*g.left_candidate) : Json(nullptr)},
         {"right_candidate", g.right_candidate ? Json(*g.right_candidate) : Json(nullptr)},
         {"left_kind", CandidateKindName(g.left_kind)},
         {"right_kind", CandidateKindName(g.right_kind)},
         {"rest_pose", g.rest_pose ? Json(*g.rest_pose) : Json(nullptr)},
         {"contacts", contacts}};
  return j;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

Distribution Distribute(std::vector<double> v) {
  Distribution d;
  d.count = static_cast<int64_t>(v.size());
  if (v.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    d.min = d.p10 = d.median = d.p90 = d.max = d.mean = nan;
    return d;
  }
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[static_cast<size_t>(std::floor(f * (v.size() - 1) + 0.5))]; };
  d.min = v.front();
  d.max = v.back();
  d.p10 = q(0.1);
  d.median = q(0.5);
  d.p90 = q(0.9);
  double sum = 0;
  for (double x : v) sum += x;
  d.mean = sum / v.size();
  return d;
}

void ValidateGrasp(const Conn& c, const GraspRecord& g) {
  auto bad = [&](const auto&... what) {
    c.Throw(Cat("grasp (run ", g.run_id, ", object ", g.object_id, ", attempt ", g.attempt,
                           "): ", what...));
  };
  if (g.attempt < 0) bad("attempt ", g.attempt, " is negative");
  const std::pair<const char*, const PoseRecord*> poses[] = {
      {"left", &g.X_OL}, {"right", &g.X_OR}, {"coa", &g.X_OC}};
  for (const auto& [name, p] : poses) {
    for (double v : {p->x, p->y, p->z, p->qw, p->qx, p->qy, p->qz}) {
      if (!std::isfinite(v)) bad(name, " pose has a non-finite value ", v);
    }
    if (!UnitLength(p->qw, p->qx, p->qy, p->qz)) bad(name, " quaternion is not unit");
  }
  const std::pair<const char*, double> values[] = {
      {"epsilon", g.epsilon},        {"gws_volume", g.gws_volume},
      {"manip_left", g.manip_left},  {"manip_right", g.manip_right},
      {"cluster_volume", g.cluster_volume}};
  for (const auto& [name, v] : values) {
    if (!std::isfinite(v)) bad(name, " is not finite (", v, ")");
  }
  if (!(g.cluster_volume > 0)) bad("cluster_volume ", g.cluster_volume, " is not > 0");
  for (int k = 0; k < kClusterExtents; ++k) {
    if (!std::isfinite(g.cluster_extents[k])) bad("cluster_extents[", k, "] is not finite");
  }
  for (int k = 0; k < kClusterExtents; k += 2) {
    if (g.cluster_extents[k] > g.cluster_extents[k + 1])
      bad("cluster_extents[", k, "] > cluster_extents[", k + 1, "] (lo > hi)");
  }
  for (const auto& [name, v] : g.joints) {
    if (!std::isfinite(v)) bad("joint '", name, "' is not finite");
  }
  if (g.contacts.empty()) bad("no contacts");
  for (const auto& ct : g.contacts) {
    if (ct.hand != 'L' && ct.hand != 'R') bad("contact hand '", ct.hand, "' is not L or R");
    if (!ct.p_OQ_O.allFinite() || !ct.n_O.allFinite()) bad("contact has a non-finite value");
    if (!UnitLength(ct.n_O.x(), ct.n_O.y(), ct.n_O.z())) bad("contact normal is not unit");
  }
}

ObjectRecord ReadObjectRow(const Stmt& s) {
  ObjectRecord o;
  o.id = s.Int(0);
  o.name = s.Text(1);
  o.mesh_path = s.Text(2);
  o.mesh_sha256 = s.Text(3);
  o.scale = s.Double(4);
  o.p_OM_O = Vec3(s.Double(5), s.Double(6), s.Double(7));
  o.torque_scale = s.Double(8);
  o.status = ObjectStatusFromName(s.Text(9));
  o.error = s.Text(10);
  o.updated_at = s.Text(11);
  return o;
}
constexpr const char* kObjectColumns =
    "id, name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, torque_scale, status, error, "
    "updated_at";

RunRecord ReadRunRow(const Stmt& s) {
  RunRecord r;
  r.id = s.Int(0);
  r.robot_id = s.Int(1);
  r.params_json = s.Text(2);
  r.seed = static_cast<uint64_t>(s.Int(3));
  r.threads = static_cast<int>(s.Int(4));
  r.version = s.Text(5);
  r.git_sha = s.Text(6);
  r.host = s.Text(7);
  r.cpu = s.Text(8);
  r.started_at = s.Text(9);
  r.finished_at = s.OptText(10);
  r.stats_json = s.OptText(11);
  return r;
}
constexpr const char* kRunColumns =
    "id, robot_id, params, seed, threads, version, git_sha, host, cpu, started_at, finished_at, stats";

constexpr const char* kStatsColumns =
    "run_id, object_id, attempts, valid_grasps, bimanual_candidates, bimanual_hypotheses, "
    "planning_time_s, cluster_count, cluster_time_s, wrench_count, wrench_time_s, collision_count, "
    "collision_time_s, extra";

Json RunJson(const RunRecord& r) {
  return Json{{"id", r.id},
              {"robot_id", r.robot_id},
              {"params", Json::parse(r.params_json, nullptr, false)},
              {"seed", r.seed},
              {"threads", r.threads},
              {"version", r.version},
              {"git_sha", r.git_sha},
              {"host", r.host},
              {"cpu", r.cpu},
              {"started_at", r.started_at},
              {"finished_at", r.finished_at ? Json(*r.finished_at) : Json(nullptr)},
              {"stats", r.stats_json ? Json::parse(*r.stats_json, nullptr, false) : Json(nullptr)}};
}

// The objects table's CREATE statement in the current schema (schemas/grasp_db.sql), so that a
// migrated file gets exactly the table a new file gets.
std::string CurrentObjectsTableSql() {
  const std::string schema = kGraspDbSchemaSql;
  const std::string head = "CREATE TABLE objects (";
  const size_t a = schema.find(head);
  const size_t b = a == std::string::npos ? a : schema.find("\n);", a);
  BIGRASP_CHECK(b != std::string::npos, "the embedded schema defines no objects table");
  return schema.substr(a, b + 3 - a);
}

// Schema version 1 -> 2: objects.status gains 'exhausted' and 'interrupted'. SQLite cannot alter a
// CHECK constraint, so the objects table is rebuilt by SQLite's documented procedure for other
// table changes (https://sqlite.org/lang_altertable.html, "Making Other Kinds Of Table Schema
// Changes"): foreign keys off (set before the transaction; Open enables them only afterwards),
// then in ONE transaction: create the new table, copy every row with its id, drop the old table,
// rename the new one (the REFERENCES objects(id) clauses of runs' neighbours name the table, so
// they now point at it), PRAGMA foreign_key_check must find nothing, user_version = 2. Any
// failure rolls the whole migration back and leaves the version-1 file as it was. Another process
// may migrate the same file concurrently: the version is re-read under the write lock.
void MigrateVersion1(Conn& c) {
  constexpr const char* kColumns =
      "id, name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, torque_scale, status, error, "
      "updated_at";
  auto count = [&](const char* sql) {
    Stmt s(c, sql);
    return s.Step() ? s.Int(0) : int64_t{-1};
  };
  c.Exec("PRAGMA foreign_keys = OFF");
  c.Exec("BEGIN IMMEDIATE");
  try {
    if (count("PRAGMA user_version") == 1) {
      std::string create = CurrentObjectsTableSql();
      create.replace(0, std::strlen("CREATE TABLE objects"), "CREATE TABLE objects_v2");
      c.Exec(create.c_str());
      c.Exec(Cat("INSERT INTO objects_v2 (", kColumns, ") SELECT ", kColumns, " FROM objects").c_str());
      if (count("SELECT count(*) FROM objects_v2") != count("SELECT count(*) FROM objects"))
        c.Throw("migrate schema 1 -> 2: the objects table did not copy completely");
      c.Exec("DROP TABLE objects");
      c.Exec("ALTER TABLE objects_v2 RENAME TO objects");
      {
        Stmt fk(c, "PRAGMA foreign_key_check");
        if (fk.Step())
          c.Throw(Cat("migrate schema 1 -> 2: ", fk.Text(0), " row ", fk.Int(1),
                      " refers to a missing ", fk.Text(2), " row; the file was not changed"));
      }
      c.Exec("PRAGMA user_version = 2");
    }
    c.Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

// The CREATE TABLE statement of `table` in the embedded schema.
std::string CurrentTableSql(const char* table) {
  const std::string schema = kGraspDbSchemaSql;
  const std::string head = Cat("CREATE TABLE ", table, " (");
  const size_t a = schema.find(head);
  const size_t b = a == std::string::npos ? a : schema.find("\n);", a);
  BIGRASP_CHECK(b != std::string::npos, "the embedded schema defines no such table");
  return schema.substr(a, b + 3 - a);
}

// Schema version 2 -> 3: grasps gain left_kind, right_kind (default 'medial': every grasp before
// was a medial candidate's) and rest_pose (NULL: planned free-floating); the rest_poses table is
// created. ALTER TABLE ADD COLUMN appends the columns where the version-3 schema has them, so a
// migrated file reads like a new one. One transaction; another process may migrate concurrently
// (the version is re-read under the write lock).
void MigrateVersion2(Conn& c) {
  auto count = [&](const char* sql) {
    Stmt s(c, sql);
    return s.Step() ? s.Int(0) : int64_t{-1};
  };
  c.Exec("BEGIN IMMEDIATE");
  try {
    if (count("PRAGMA user_version") == 2) {
      c.Exec("ALTER TABLE grasps ADD COLUMN left_kind TEXT NOT NULL DEFAULT 'medial' "
             "CHECK (left_kind IN ('medial', 'palm'))");
      c.Exec("ALTER TABLE grasps ADD COLUMN right_kind TEXT NOT NULL DEFAULT 'medial' "
             "CHECK (right_kind IN ('medial', 'palm'))");
      c.Exec("ALTER TABLE grasps ADD COLUMN rest_pose INTEGER CHECK (rest_pose IS NULL OR rest_pose >= 0)");
      c.Exec(CurrentTableSql("rest_poses").c_str());
      c.Exec("PRAGMA user_version = 3");
    }
    c.Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

}  // namespace

ExportFormat ExportFormatFromName(const std::string& name) {
  if (name == "json") return ExportFormat::kJson;
  if (name == "csv") return ExportFormat::kCsv;
  Fail("export format '", name, "': unknown; expected json or csv");
}

struct GraspDb::Impl {
  Conn c;
  bool read_only = false;
  int version_at_open = 0;
  ~Impl() {
    if (c.db) sqlite3_close_v2(c.db);
  }
  GraspRecord ReadGraspRow(const Stmt& s, Stmt& contacts) const {
    GraspRecord g;
    g.id = s.Int(0);
    g.run_id = s.Int(1);
    g.object_id = s.Int(2);
    g.attempt = s.Int(3);
    ReadPose(s, 4, &g.X_OL);
    ReadPose(s, 11, &g.X_OR);
    ReadPose(s, 18, &g.X_OC);
    const Json joints = Json::parse(s.Text(25), nullptr, false);
    if (!joints.is_object()) c.Throw(Cat("grasp ", g.id, ": joints is not a JSON object"));
    for (const auto& [name, v] : joints.items()) {
      if (!v.is_number()) c.Throw(Cat("grasp ", g.id, ": joint '", name, "' not a number"));
      g.joints[name] = v.get<double>();
    }
    g.epsilon = s.Double(26);
    g.gws_volume = s.Double(27);
    g.manip_left = s.Double(28);
    g.manip_right = s.Double(29);
    g.cluster_volume = s.Double(30);
    const Json ext = Json::parse(s.Text(31), nullptr, false);
    if (!ext.is_array() || ext.size() != kClusterExtents)
      c.Throw(Cat("grasp ", g.id, ": cluster_extents is not an array of 12 numbers"));
    for (int k = 0; k < kClusterExtents; ++k) {
      if (!ext[k].is_number())
        c.Throw(Cat("grasp ", g.id, ": cluster_extents[", k, "] is not a number"));
      g.cluster_extents[k] = ext[k].get<double>();
    }
    g.left_candidate = s.OptInt(32);
    g.right_candidate = s.OptInt(33);
    g.left_kind = CandidateKindFromName(s.Text(34));
    g.right_kind = CandidateKindFromName(s.Text(35));
    g.rest_pose = s.OptInt(36);
    contacts.Bind(1, g.id);
    while (contacts.Step()) {
      ContactRecord ct;
      const std::string hand = contacts.Text(0);
      ct.hand = hand.empty() ? '?' : hand[0];
      ct.link = contacts.Text(1);
      ct.p_OQ_O = Vec3(contacts.Double(2), contacts.Double(3), contacts.Double(4));
      ct.n_O = Vec3(contacts.Double(5), contacts.Double(6), contacts.Double(7));
      g.contacts.push_back(std::move(ct));
    }
    contacts.Reset();
    return g;
  }
  void RequireWritable() const {
    if (read_only) c.Throw("database opened read-only");
  }
};

int GraspDb::SchemaVersion() { return kGraspDbSchemaVersion; }
const char* GraspDb::SchemaSql() { return kGraspDbSchemaSql; }

GraspDb::GraspDb(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GraspDb::GraspDb(GraspDb&&) noexcept = default;
GraspDb& GraspDb::operator=(GraspDb&&) noexcept = default;
GraspDb::~GraspDb() = default;
const std::string& GraspDb::path() const { return impl_->c.path; }
int GraspDb::schema_version_at_open() const { return impl_->version_at_open; }

GraspDb GraspDb::Open(const std::string& path, OpenMode mode) {
  auto impl = std::make_unique<Impl>();
  Conn& c = impl->c;
  c.path = path;
  c.op = "open grasp db";
  impl->read_only = mode == OpenMode::kReadOnly;
  if (mode != OpenMode::kCreate && !FileExists(path)) c.Throw("no such file");
  int flags = SQLITE_OPEN_NOMUTEX;
  if (mode == OpenMode::kReadOnly) {
    flags |= SQLITE_OPEN_READONLY;
  } else {
    flags |= SQLITE_OPEN_READWRITE;
    if (mode == OpenMode::kCreate) flags |= SQLITE_OPEN_CREATE;
  }
  if (sqlite3_open_v2(path.c_str(), &c.db, flags, nullptr) != SQLITE_OK) c.ThrowSqlite();
  sqlite3_busy_timeout(c.db, 30000);

  auto pragma_int = [&](const char* sql) {
    Stmt s(c, sql);
    return s.Step() ? s.Int(0) : int64_t{0};
  };
  auto table_count = [&] { return pragma_int("SELECT count(*) FROM sqlite_master"); };
  int64_t app_id = pragma_int("PRAGMA application_id");  // first read: NOTADB / CORRUPT show here
  int64_t version = pragma_int("PRAGMA user_version");
  if (mode == OpenMode::kCreate && app_id == 0 && version == 0 && table_count() == 0) {
    c.Exec("PRAGMA journal_mode = WAL");
    c.Exec("BEGIN IMMEDIATE");
    try {
      if (table_count() == 0) c.Exec(kGraspDbSchemaSql);  // re-checked under the write lock
      c.Exec("COMMIT");
    } catch (...) {
      sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
    app_id = pragma_int("PRAGMA application_id");
    version = pragma_int("PRAGMA user_version");
  }
  if (app_id != kApplicationId) {
    c.Throw(Cat("not a bigrasp database (user_version ", version, ", expected ",
                           kGraspDbSchemaVersion, ")"));
  }
  static_assert(kGraspDbSchemaVersion == 3, "add the migration from the previous schema version");
  impl->version_at_open = static_cast<int>(version);
  if (version == 1 && mode != OpenMode::kReadOnly) {
    MigrateVersion1(c);
    version = pragma_int("PRAGMA user_version");
  }
  if (version == 2 && mode != OpenMode::kReadOnly) {
    MigrateVersion2(c);
    version = pragma_int("PRAGMA user_version");
  }
  if (version == 1 || version == 2) {
    c.Throw(Cat("schema version ", version, " is older than this bigrasp's ", kGraspDbSchemaVersion,
                "; migrate it in place with 'bigrasp db migrate ", path,
                "' (any plan into it does the same)"));
  }
  if (version != kGraspDbSchemaVersion) {
    c.Throw(Cat("schema version ", version, " is not supported (expected ",
                           kGraspDbSchemaVersion, "); written by another bigrasp version"));
  }
  {
    Stmt s(c, "SELECT count(*) FROM sqlite_master WHERE type IN ('table', 'index', 'trigger')");
    s.Step();  // reads every schema page
    for (const char* table : {"robots", "objects", "runs", "run_object_stats", "grasps", "contacts",
                              "grasps_coa_rtree", "rest_poses"}) {
      Stmt t(c, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
      t.Bind(1, table);
      if (!t.Step()) c.Throw(Cat("not a bigrasp database (missing table '", table, "')"));
    }
  }
  if (mode != OpenMode::kReadOnly) {
    Stmt s(c, "PRAGMA journal_mode = WAL");
    if (!s.Step() || s.Text(0) != "wal") c.Throw("cannot switch to WAL journal mode");
  }
  c.Exec("PRAGMA synchronous = NORMAL");
  c.Exec("PRAGMA foreign_keys = ON");
  c.op = "grasp db";
  return GraspDb(std::move(impl));
}

void GraspDb::Transaction(const std::function<void()>& body) {
  Conn& c = impl_->c;
  const bool outer = sqlite3_get_autocommit(c.db) != 0;
  c.Exec(outer ? "BEGIN IMMEDIATE" : "SAVEPOINT bigrasp_tx");
  try {
    body();
    c.Exec(outer ? "COMMIT" : "RELEASE bigrasp_tx");
  } catch (...) {
    if (outer) {
      sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
    } else {
      sqlite3_exec(c.db, "ROLLBACK TO bigrasp_tx; RELEASE bigrasp_tx", nullptr, nullptr, nullptr);
    }
    throw;
  }
}

// ---- robots, objects, runs ----------------------------------------------------------------------

int64_t GraspDb::UpsertRobot(const RobotRecord& r) {
  Conn& c = impl_->c;
  OpScope op(c, "upsert robot into");
  impl_->RequireWritable();
  int64_t id = 0;
  Transaction([&] {
    Stmt find(c, "SELECT id FROM robots WHERE name = ? AND profile_sha256 = ? AND urdf_sha256 = ?");
    find.Bind(1, r.name).Bind(2, r.profile_sha256).Bind(3, r.urdf_sha256);
    if (find.Step()) {
      id = find.Int(0);
      return;
    }
    Stmt ins(c,
             "INSERT INTO robots (name, profile_sha256, urdf_sha256, profile_json, created_at) "
             "VALUES (?, ?, ?, ?, ?)");
    ins.Bind(1, r.name).Bind(2, r.profile_sha256).Bind(3, r.urdf_sha256).Bind(4, r.profile_json);
    ins.Bind(5, r.created_at.empty() ? UtcNowIso8601() : r.created_at);
    ins.Run();
    id = sqlite3_last_insert_rowid(c.db);
  });
  return id;
}

int64_t GraspDb::UpsertObject(const ObjectRecord& o) {
  Conn& c = impl_->c;
  OpScope op(c, "upsert object into");
  impl_->RequireWritable();
  if (!(o.scale > 0) || !(o.torque_scale > 0) || !o.p_OM_O.allFinite()) {
    c.Throw(Cat("object '", o.name, "': scale and torque_scale must be > 0, com finite"));
  }
  int64_t id = 0;
  Transaction([&] {
    Stmt find(c, "SELECT id, mesh_sha256, scale FROM objects WHERE name = ?");
    find.Bind(1, o.name);
    const std::string now = UtcNowIso8601();
    if (find.Step()) {
      id = find.Int(0);
      if (find.Text(1) != o.mesh_sha256 || find.Double(2) != o.scale) {
        Stmt n(c, "SELECT count(*) FROM grasps WHERE object_id = ?");
        n.Bind(1, id);
        n.Step();
        if (n.Int(0) > 0) {
          c.Throw(Cat("object '", o.name, "': mesh sha256/scale differ from the stored ",
                                 "ones and ", n.Int(0), " grasps refer to the stored mesh"));
        }
      }
      Stmt up(c,
              "UPDATE objects SET mesh_path = ?, mesh_sha256 = ?, scale = ?, com_x = ?, com_y = ?, "
              "com_z = ?, torque_scale = ?, updated_at = ? WHERE id = ?");
      up.Bind(1, o.mesh_path).Bind(2, o.mesh_sha256).Bind(3, o.scale).Bind(4, o.p_OM_O.x());
      up.Bind(5, o.p_OM_O.y()).Bind(6, o.p_OM_O.z()).Bind(7, o.torque_scale).Bind(8, now).Bind(9, id);
      up.Run();
      return;
    }
    Stmt ins(c,
             "INSERT INTO objects (name, mesh_path, mesh_sha256, scale, com_x, com_y, com_z, "
             "torque_scale, status, error, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    ins.Bind(1, o.name).Bind(2, o.mesh_path).Bind(3, o.mesh_sha256).Bind(4, o.scale);
    ins.Bind(5, o.p_OM_O.x()).Bind(6, o.p_OM_O.y()).Bind(7, o.p_OM_O.z()).Bind(8, o.torque_scale);
    ins.Bind(9, ObjectStatusName(o.status)).Bind(10, o.error).Bind(11, now);
    ins.Run();
    id = sqlite3_last_insert_rowid(c.db);
  });
  return id;
}

std::optional<ObjectRecord> GraspDb::FindObject(const std::string& name) const {
  OpScope op(impl_->c, "read object from");
  Stmt s(impl_->c, (std::string("SELECT ") + kObjectColumns + " FROM objects WHERE name = ?").c_str());
  s.Bind(1, name);
  if (!s.Step()) return std::nullopt;
  return ReadObjectRow(s);
}

std::optional<ObjectRecord> GraspDb::ReadObject(int64_t object_id) const {
  OpScope op(impl_->c, "read object from");
  Stmt s(impl_->c, (std::string("SELECT ") + kObjectColumns + " FROM objects WHERE id = ?").c_str());
  s.Bind(1, object_id);
  if (!s.Step()) return std::nullopt;
  return ReadObjectRow(s);
}

std::vector<ObjectRecord> GraspDb::ListObjects() const {
  OpScope op(impl_->c, "list objects in");
  Stmt s(impl_->c, (std::string("SELECT ") + kObjectColumns + " FROM objects ORDER BY id").c_str());
  std::vector<ObjectRecord> out;
  while (s.Step()) out.push_back(ReadObjectRow(s));
  return out;
}

std::vector<RobotRecord> GraspDb::ListRobots() const {
  OpScope op(impl_->c, "list robots in");
  Stmt s(impl_->c,
         "SELECT id, name, profile_sha256, urdf_sha256, profile_json, created_at FROM robots "
         "ORDER BY id");
  std::vector<RobotRecord> out;
  while (s.Step()) {
    out.push_back(RobotRecord{s.Int(0), s.Text(1), s.Text(2), s.Text(3), s.Text(4), s.Text(5)});
  }
  return out;
}

void GraspDb::SetObjectStatus(int64_t object_id, ObjectStatus status, const std::string& error) {
  Conn& c = impl_->c;
  OpScope op(c, "set object status in");
  impl_->RequireWritable();
  Stmt s(c, "UPDATE objects SET status = ?, error = ?, updated_at = ? WHERE id = ?");
  s.Bind(1, ObjectStatusName(status)).Bind(2, error).Bind(3, UtcNowIso8601()).Bind(4, object_id);
  s.Run();
  if (sqlite3_changes(c.db) != 1) c.Throw(Cat("no object with id ", object_id));
}

int64_t GraspDb::BeginRun(RunRecord r) {
  Conn& c = impl_->c;
  OpScope op(c, "begin run in");
  impl_->RequireWritable();
  if (r.version.empty()) r.version = Version();
  if (r.git_sha.empty()) r.git_sha = GitSha();
  if (r.host.empty()) r.host = HostName();
  if (r.cpu.empty()) r.cpu = CpuModel();
  if (r.started_at.empty()) r.started_at = UtcNowIso8601();
  Stmt s(c,
         "INSERT INTO runs (robot_id, params, seed, threads, version, git_sha, host, cpu, started_at) "
         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, r.robot_id).Bind(2, r.params_json).Bind(3, static_cast<int64_t>(r.seed)).Bind(4, r.threads);
  s.Bind(5, r.version).Bind(6, r.git_sha).Bind(7, r.host).Bind(8, r.cpu).Bind(9, r.started_at);
  s.Run();
  return sqlite3_last_insert_rowid(c.db);
}

void GraspDb::FinishRun(int64_t run_id, const std::string& stats_json) {
  Conn& c = impl_->c;
  OpScope op(c, "finish run in");
  impl_->RequireWritable();
  Stmt s(c, "UPDATE runs SET finished_at = ?, stats = ? WHERE id = ?");
  s.Bind(1, UtcNowIso8601()).Bind(2, stats_json).Bind(3, run_id);
  s.Run();
  if (sqlite3_changes(c.db) != 1) c.Throw(Cat("no run with id ", run_id));
}

std::optional<RunRecord> GraspDb::ReadRun(int64_t run_id) const {
  OpScope op(impl_->c, "read run from");
  Stmt s(impl_->c, (std::string("SELECT ") + kRunColumns + " FROM runs WHERE id = ?").c_str());
  s.Bind(1, run_id);
  if (!s.Step()) return std::nullopt;
  return ReadRunRow(s);
}

std::vector<RunRecord> GraspDb::ListRuns() const {
  OpScope op(impl_->c, "list runs in");
  Stmt s(impl_->c, (std::string("SELECT ") + kRunColumns + " FROM runs ORDER BY id").c_str());
  std::vector<RunRecord> out;
  while (s.Step()) out.push_back(ReadRunRow(s));
  return out;
}

void GraspDb::UpsertRunStats(const RunObjectStats& t) {
  Conn& c = impl_->c;
  OpScope op(c, "write run stats into");
  impl_->RequireWritable();
  Stmt s(c, (std::string("INSERT OR REPLACE INTO run_object_stats (") + kStatsColumns +
             ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
                .c_str());
  s.Bind(1, t.run_id).Bind(2, t.object_id).Bind(3, t.attempts).Bind(4, t.valid_grasps);
  s.Bind(5, t.bimanual_candidates).Bind(6, t.bimanual_hypotheses).Bind(7, t.planning_time_s);
  s.Bind(8, t.cluster_count).Bind(9, t.cluster_time_s).Bind(10, t.wrench_count);
  s.Bind(11, t.wrench_time_s).Bind(12, t.collision_count).Bind(13, t.collision_time_s);
  s.Bind(14, t.extra_json);
  s.Run();
}

std::vector<RunObjectStats> GraspDb::ReadRunStats(int64_t run_id) const {
  OpScope op(impl_->c, "read run stats from");
  Stmt s(impl_->c, (std::string("SELECT ") + kStatsColumns +
                    " FROM run_object_stats WHERE run_id = ? ORDER BY object_id")
                       .c_str());
  s.Bind(1, run_id);
  std::vector<RunObjectStats> out;
  while (s.Step()) {
    RunObjectStats t;
    t.run_id = s.Int(0);
    t.object_id = s.Int(1);
    t.attempts = s.Int(2);
    t.valid_grasps = s.Int(3);
    t.bimanual_candidates = s.Int(4);
    t.bimanual_hypotheses = s.Int(5);
    t.planning_time_s = s.Double(6);
    t.cluster_count = s.Int(7);
    t.cluster_time_s = s.Double(8);
    t.wrench_count = s.Int(9);
    t.wrench_time_s = s.Double(10);
    t.collision_count = s.Int(11);
    t.collision_time_s = s.Double(12);
    t.extra_json = s.Text(13);
    out.push_back(std::move(t));
  }
  return out;
}

// ---- grasps -------------------------------------------------------------------------------------

InsertResult GraspDb::InsertGrasps(const std::vector<GraspRecord>& grasps) {
  Conn& c = impl_->c;
  OpScope op(c, "insert grasps into");
  impl_->RequireWritable();
  for (const auto& g : grasps) ValidateGrasp(c, g);
  InsertResult result;
  Transaction([&] {
    Stmt ins(c,
             "INSERT INTO grasps (run_id, object_id, attempt, "
             "left_x, left_y, left_z, left_qw, left_qx, left_qy, left_qz, "
             "right_x, right_y, right_z, right_qw, right_qx, right_qy, right_qz, "
             "coa_x, coa_y, coa_z, coa_qw, coa_qx, coa_qy, coa_qz, "
             "joints, epsilon, gws_volume, manip_left, manip_right, cluster_volume, "
             "cluster_extents, left_candidate, right_candidate, left_kind, right_kind, rest_pose) "
             "VALUES (?, ?, ?, "
             "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
             "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (run_id, object_id, attempt) DO NOTHING");
    Stmt con(c,
             "INSERT INTO contacts (grasp_id, hand, link, px, py, pz, nx, ny, nz) "
             "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const auto& g : grasps) {
      ins.Bind(1, g.run_id).Bind(2, g.object_id).Bind(3, g.attempt);
      int i = BindPose(ins, 4, g.X_OL);
      i = BindPose(ins, i, g.X_OR);
      i = BindPose(ins, i, g.X_OC);
      ins.Bind(i++, DumpJson(Json(g.joints)));
      for (double v : {g.epsilon, g.gws_volume, g.manip_left, g.manip_right, g.cluster_volume}) {
        ins.Bind(i++, v);
      }
      ins.Bind(i++, DumpJson(Json(g.cluster_extents)));
      ins.Bind(i++, g.left_candidate);
      ins.Bind(i++, g.right_candidate);
      ins.Bind(i++, std::string(CandidateKindName(g.left_kind)));
      ins.Bind(i++, std::string(CandidateKindName(g.right_kind)));
      ins.Bind(i++, g.rest_pose);
      ins.Run();
      if (sqlite3_changes(c.db) == 0) {
        ++result.skipped;
        continue;
      }
      ++result.inserted;
      const int64_t id = sqlite3_last_insert_rowid(c.db);
      for (const auto& ct : g.contacts) {
        con.Bind(1, id).Bind(2, std::string(1, ct.hand)).Bind(3, ct.link);
        con.Bind(4, ct.p_OQ_O.x()).Bind(5, ct.p_OQ_O.y()).Bind(6, ct.p_OQ_O.z());
        con.Bind(7, ct.n_O.x()).Bind(8, ct.n_O.y()).Bind(9, ct.n_O.z());
        con.Run();
      }
    }
  });
  return result;
}

void GraspDb::SetRestPoses(int64_t object_id, const std::vector<RestPoseRecord>& poses) {
  impl_->RequireWritable();
  Conn& c = impl_->c;
  for (const auto& p : poses) {
    if (!(p.probability >= 0 && p.probability <= 1))
      c.Throw(Cat("rest pose ", p.pose, " of object ", object_id, ": probability ", p.probability, " not in [0, 1]"));
    if (!UnitLength(p.X_SO.qw, p.X_SO.qx, p.X_SO.qy, p.X_SO.qz))
      c.Throw(Cat("rest pose ", p.pose, " of object ", object_id, ": quaternion is not unit"));
    for (double v : {p.X_SO.x, p.X_SO.y, p.X_SO.z})
      if (!std::isfinite(v)) c.Throw(Cat("rest pose ", p.pose, " of object ", object_id, ": non-finite position"));
  }
  Transaction([&] {
    {
      Stmt del(c, "DELETE FROM rest_poses WHERE object_id = ?");
      del.Bind(1, object_id);
      del.Run();
    }
    Stmt ins(c, "INSERT INTO rest_poses (object_id, pose, probability, x, y, z, qw, qx, qy, qz) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (const auto& p : poses) {
      ins.Bind(1, object_id).Bind(2, p.pose).Bind(3, p.probability);
      BindPose(ins, 4, p.X_SO);
      ins.Run();
    }
  });
}

std::vector<RestPoseRecord> GraspDb::ReadRestPoses(int64_t object_id) const {
  Stmt s(impl_->c, "SELECT object_id, pose, probability, x, y, z, qw, qx, qy, qz FROM rest_poses "
                   "WHERE object_id = ? ORDER BY pose");
  s.Bind(1, object_id);
  std::vector<RestPoseRecord> out;
  while (s.Step()) {
    RestPoseRecord r;
    r.object_id = s.Int(0);
    r.pose = s.Int(1);
    r.probability = s.Double(2);
    ReadPose(s, 3, &r.X_SO);
    out.push_back(r);
  }
  return out;
}

InsertResult GraspDb::InsertGrasps(std::vector<GraspRecord>* grasps) {
  const InsertResult r = InsertGrasps(static_cast<const std::vector<GraspRecord>&>(*grasps));
  OpScope op(impl_->c, "insert grasps into");
  Stmt s(impl_->c, "SELECT id FROM grasps WHERE run_id = ? AND object_id = ? AND attempt = ?");
  for (auto& g : *grasps) {
    s.Bind(1, g.run_id).Bind(2, g.object_id).Bind(3, g.attempt);
    g.id = s.Step() ? s.Int(0) : 0;
    s.Reset();
  }
  return r;
}

std::set<int64_t> GraspDb::AttemptsDone(int64_t run_id, int64_t object_id) const {
  OpScope op(impl_->c, "read attempts from");
  Stmt s(impl_->c, "SELECT attempt FROM grasps WHERE run_id = ? AND object_id = ?");
  s.Bind(1, run_id).Bind(2, object_id);
  std::set<int64_t> out;
  while (s.Step()) out.insert(s.Int(0));
  return out;
}

int64_t GraspDb::MaxAttempt(int64_t run_id, int64_t object_id) const {
  OpScope op(impl_->c, "read attempts from");
  Stmt s(impl_->c, "SELECT max(attempt) FROM grasps WHERE run_id = ? AND object_id = ?");
  s.Bind(1, run_id).Bind(2, object_id);
  if (!s.Step() || s.IsNull(0)) return -1;
  return s.Int(0);
}

namespace {
// WHERE clause for a filter; parameters bound in this order: object_id, run_id, min_epsilon,
// attempt_below, limit.
std::string FilterSql(const GraspFilter& f) {
  std::string sql = " WHERE 1";
  if (f.object_id) sql += " AND object_id = ?";
  if (f.run_id) sql += " AND run_id = ?";
  if (f.min_epsilon) sql += " AND epsilon >= ?";
  if (f.attempt_below) sql += " AND attempt < ?";
  return sql;
}
int BindFilter(Stmt& s, const GraspFilter& f) {
  int i = 1;
  if (f.object_id) s.Bind(i++, *f.object_id);
  if (f.run_id) s.Bind(i++, *f.run_id);
  if (f.min_epsilon) s.Bind(i++, *f.min_epsilon);
  if (f.attempt_below) s.Bind(i++, *f.attempt_below);
  return i;
}
}  // namespace

int64_t GraspDb::CountGrasps(const GraspFilter& filter) const {
  OpScope op(impl_->c, "count grasps in");
  Stmt s(impl_->c, ("SELECT count(*) FROM grasps" + FilterSql(filter)).c_str());
  BindFilter(s, filter);
  s.Step();
  const int64_t n = s.Int(0);
  return filter.limit ? std::min(n, *filter.limit) : n;
}

void GraspDb::ForEachGrasp(const GraspFilter& filter,
                           const std::function<void(const GraspRecord&)>& visit) const {
  OpScope op(impl_->c, "read grasps from");
  Stmt s(impl_->c, (std::string("SELECT ") + kGraspColumns + " FROM grasps" + FilterSql(filter) +
                    " ORDER BY run_id, object_id, attempt LIMIT ?")
                       .c_str());
  const int i = BindFilter(s, filter);
  s.Bind(i, filter.limit ? *filter.limit : int64_t{-1});
  Stmt contacts(impl_->c,
                "SELECT hand, link, px, py, pz, nx, ny, nz FROM contacts WHERE grasp_id = ? "
                "ORDER BY rowid");
  while (s.Step()) visit(impl_->ReadGraspRow(s, contacts));
}

std::vector<GraspRecord> GraspDb::ReadGrasps(int64_t object_id, GraspFilter filter) const {
  filter.object_id = object_id;
  std::vector<GraspRecord> out;
  ForEachGrasp(filter, [&](const GraspRecord& g) { out.push_back(g); });
  return out;
}

std::optional<GraspRecord> GraspDb::ReadGrasp(int64_t grasp_id) const {
  OpScope op(impl_->c, "read grasp from");
  Stmt s(impl_->c, (std::string("SELECT ") + kGraspColumns + " FROM grasps WHERE id = ?").c_str());
  s.Bind(1, grasp_id);
  Stmt contacts(impl_->c,
                "SELECT hand, link, px, py, pz, nx, ny, nz FROM contacts WHERE grasp_id = ? "
                "ORDER BY rowid");
  if (!s.Step()) return std::nullopt;
  return impl_->ReadGraspRow(s, contacts);
}

std::vector<int64_t> GraspDb::QueryCoaBox(int64_t object_id, const Box3& b) const {
  OpScope op(impl_->c, "query coa box in");
  // The R*Tree prunes (its float boxes contain the stored doubles); the exact test is on grasps.
  Stmt s(impl_->c,
         "SELECT g.id FROM grasps_coa_rtree AS r CROSS JOIN grasps AS g ON g.id = r.id "
         "WHERE r.max_x >= ?1 AND r.min_x <= ?2 AND r.max_y >= ?3 AND r.min_y <= ?4 "
         "AND r.max_z >= ?5 AND r.min_z <= ?6 AND g.object_id = ?7 "
         "AND g.coa_x BETWEEN ?1 AND ?2 AND g.coa_y BETWEEN ?3 AND ?4 AND g.coa_z BETWEEN ?5 AND ?6 "
         "ORDER BY g.id");
  s.Bind(1, b.min.x()).Bind(2, b.max.x()).Bind(3, b.min.y()).Bind(4, b.max.y());
  s.Bind(5, b.min.z()).Bind(6, b.max.z()).Bind(7, object_id);
  std::vector<int64_t> out;
  while (s.Step()) out.push_back(s.Int(0));
  return out;
}

// ---- merging (db/merge.h) -----------------------------------------------------------------------

std::map<std::pair<int64_t, int64_t>, int64_t> GraspDb::CountGraspsByRunObject() const {
  OpScope op(impl_->c, "count grasps in");
  Stmt s(impl_->c, "SELECT run_id, object_id, count(*) FROM grasps GROUP BY run_id, object_id");
  std::map<std::pair<int64_t, int64_t>, int64_t> out;
  while (s.Step()) out[{s.Int(0), s.Int(1)}] = s.Int(2);
  return out;
}

void GraspDb::SetRunSpan(int64_t run_id, const std::string& started_at,
                         const std::optional<std::string>& finished_at,
                         const std::optional<std::string>& stats_json) {
  Conn& c = impl_->c;
  OpScope op(c, "update run in");
  impl_->RequireWritable();
  Stmt s(c, "UPDATE runs SET started_at = ?, finished_at = ?, stats = ? WHERE id = ?");
  s.Bind(1, started_at).Bind(2, finished_at).Bind(3, stats_json).Bind(4, run_id);
  s.Run();
  if (sqlite3_changes(c.db) != 1) c.Throw(Cat("no run with id ", run_id));
}

// ---- inspection ---------------------------------------------------------------------------------

DbInfo GraspDb::Info() const {
  Conn& c = impl_->c;
  OpScope op(c, "read info from");
  DbInfo info;
  auto count = [&](const char* sql) {
    Stmt s(c, sql);
    s.Step();
    return s.Int(0);
  };
  info.path = c.path;
  info.schema_version = static_cast<int>(count("PRAGMA user_version"));
  info.file_bytes = FileBytes(c.path) + FileBytes(c.path + "-wal");
  info.robots = count("SELECT count(*) FROM robots");
  info.objects = count("SELECT count(*) FROM objects");
  info.runs = count("SELECT count(*) FROM runs");
  info.grasps = count("SELECT count(*) FROM grasps");
  info.contacts = count("SELECT count(*) FROM contacts");
  info.robot_list = ListRobots();
  info.run_list = ListRuns();
  Stmt eps(c, "SELECT epsilon, cluster_volume FROM grasps WHERE object_id = ?");
  for (auto& o : ListObjects()) {
    ObjectInfo oi;
    std::vector<double> e, v;
    eps.Bind(1, o.id);
    while (eps.Step()) {
      e.push_back(eps.Double(0));
      v.push_back(eps.Double(1));
    }
    eps.Reset();
    oi.grasps = static_cast<int64_t>(e.size());
    oi.epsilon = Distribute(std::move(e));
    oi.cluster_volume = Distribute(std::move(v));
    oi.object = std::move(o);
    info.object_list.push_back(std::move(oi));
  }
  for (const auto& r : info.run_list) {
    for (auto& t : ReadRunStats(r.id)) info.stats.push_back(std::move(t));
  }
  return info;
}

std::string FormatInfo(const DbInfo& info) {
  std::ostringstream os;
  os.precision(4);
  os << "database: " << info.path << " (schema " << info.schema_version << ", " << info.file_bytes
     << " bytes)\n";
  os << "counts: " << info.robots << " robots, " << info.objects << " objects, " << info.runs
     << " runs, " << info.grasps << " grasps, " << info.contacts << " contacts\n";
  for (const auto& r : info.robot_list) {
    os << "robot " << r.id << ": " << r.name << " (profile " << r.profile_sha256.substr(0, 12)
       << ", urdf " << r.urdf_sha256.substr(0, 12) << ")\n";
  }
  for (const auto& r : info.run_list) {
    os << "run " << r.id << ": robot " << r.robot_id << ", seed " << r.seed << ", bigrasp "
       << r.version << " (" << r.git_sha << "), " << r.host << ", started " << r.started_at
       << ", " << (r.finished_at ? "finished " + *r.finished_at : std::string("not finished"))
       << "\n";
  }
  if (!info.object_list.empty()) {
    std::map<std::string, int64_t> by_status;
    for (const auto& oi : info.object_list) ++by_status[ObjectStatusName(oi.object.status)];
    os << "objects by status:";
    const char* sep = " ";
    for (ObjectStatus st : {ObjectStatus::kDone, ObjectStatus::kExhausted, ObjectStatus::kFailed,
                            ObjectStatus::kInterrupted, ObjectStatus::kRunning, ObjectStatus::kPending}) {
      const auto it = by_status.find(ObjectStatusName(st));
      if (it == by_status.end()) continue;
      os << sep << it->second << " " << it->first;
      sep = ", ";
    }
    if (by_status.count(ObjectStatusName(ObjectStatus::kRunning)))
      os << " ('running' outside a plan: the plan was killed; the same plan command resumes it)";
    os << "\n";
  }
  for (const auto& oi : info.object_list) {
    const auto& o = oi.object;
    os << "object " << o.id << ": " << o.name << " [" << ObjectStatusName(o.status) << "] "
       << oi.grasps << " grasps";
    if (oi.grasps > 0) {
      const auto& e = oi.epsilon;
      os << "; epsilon min " << e.min << " p10 " << e.p10 << " median " << e.median << " p90 "
         << e.p90 << " max " << e.max << "; cluster volume median " << oi.cluster_volume.median;
    }
    if (!o.error.empty())
      os << (o.status == ObjectStatus::kExhausted ? "; reason: " : "; error: ") << o.error;
    os << "\n";
  }
  for (const auto& t : info.stats) {
    os << "stats run " << t.run_id << " object " << t.object_id << ": " << t.valid_grasps
       << " valid of " << t.attempts << " attempts; per valid grasp " << t.TimePerValidGrasp() * 1e3
       << " ms, " << t.CandidatesPerValidGrasp() << " candidates, " << t.HypothesesPerValidGrasp()
       << " bi-grasps; per hypothesis: cluster " << t.ClusterTimePerHypothesis() * 1e3
       << " ms, wrench " << t.WrenchTimePerHypothesis() * 1e3 << " ms, collision "
       << t.CollisionTimePerCheck() * 1e3 << " ms\n";
  }
  return os.str();
}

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

void GraspDb::Export(ExportFormat format, std::ostream& out) const {
  Conn& c = impl_->c;
  // One read transaction: a consistent snapshot even while a writer is appending (unless the
  // caller already holds a transaction, which gives the same guarantee).
  const bool own_tx = sqlite3_get_autocommit(c.db) != 0;
  if (own_tx) c.Exec("BEGIN");
  try {
    std::map<int64_t, std::string> object_names;
    for (const auto& o : ListObjects()) object_names[o.id] = o.name;
    if (format == ExportFormat::kJson) {
      Json robots = Json::array(), objects = Json::array(), runs = Json::array(),
           stats = Json::array();
      for (const auto& r : ListRobots()) {
        robots.push_back({{"id", r.id},
                          {"name", r.name},
                          {"profile_sha256", r.profile_sha256},
                          {"urdf_sha256", r.urdf_sha256},
                          {"profile", Json::parse(r.profile_json, nullptr, false)},
                          {"created_at", r.created_at}});
      }
      for (const auto& o : ListObjects()) {
        objects.push_back({{"id", o.id},
                           {"name", o.name},
                           {"mesh_path", o.mesh_path},
                           {"mesh_sha256", o.mesh_sha256},
                           {"scale", o.scale},
                           {"com", {o.p_OM_O.x(), o.p_OM_O.y(), o.p_OM_O.z()}},
                           {"torque_scale", o.torque_scale},
                           {"status", ObjectStatusName(o.status)},
                           {"error", o.error},
                           {"updated_at", o.updated_at}});
      }
      for (const auto& r : ListRuns()) {
        runs.push_back(RunJson(r));
        for (const auto& t : ReadRunStats(r.id)) {
          stats.push_back({{"run_id", t.run_id},
                           {"object_id", t.object_id},
                           {"attempts", t.attempts},
                           {"valid_grasps", t.valid_grasps},
                           {"bimanual_candidates", t.bimanual_candidates},
                           {"bimanual_hypotheses", t.bimanual_hypotheses},
                           {"planning_time_s", t.planning_time_s},
                           {"cluster_count", t.cluster_count},
                           {"cluster_time_s", t.cluster_time_s},
                           {"wrench_count", t.wrench_count},
                           {"wrench_time_s", t.wrench_time_s},
                           {"collision_count", t.collision_count},
                           {"collision_time_s", t.collision_time_s},
                           {"extra", Json::parse(t.extra_json, nullptr, false)}});
        }
      }
      out << "{\"schema_version\":" << kGraspDbSchemaVersion << ",\n\"robots\":" << DumpJson(robots)
          << ",\n\"objects\":" << DumpJson(objects) << ",\n\"runs\":" << DumpJson(runs)
          << ",\n\"run_object_stats\":" << DumpJson(stats) << ",\n\"grasps\":[";
      bool first = true;
      ForEachGrasp({}, [&](const GraspRecord& g) {
        out << (first ? "\n" : ",\n") << DumpJson(GraspJson(g));
        first = false;
      });
      out << "\n]}\n";
    } else {
      out << "id,run_id,object_id,object,attempt";
      for (const char* p : {"left", "right", "coa"}) {
        for (const char* f : {"x", "y", "z", "qw", "qx", "qy", "qz"}) out << ',' << p << '_' << f;
      }
      out << ",epsilon,gws_volume,manip_left,manip_right,cluster_volume";
      for (const char* a : {"x", "y", "z", "roll", "pitch", "yaw"}) {
        out << ",cluster_lo_" << a << ",cluster_hi_" << a;
      }
      out << ",left_candidate,right_candidate,left_kind,right_kind,rest_pose,contacts,joints\n";
      auto opt = [](const std::optional<int64_t>& v) { return v ? std::to_string(*v) : std::string(); };
      ForEachGrasp({}, [&](const GraspRecord& g) {
        out << g.id << ',' << g.run_id << ',' << g.object_id << ',' << CsvField(object_names[g.object_id])
            << ',' << g.attempt;
        for (const PoseRecord* p : {&g.X_OL, &g.X_OR, &g.X_OC}) {
          for (double v : {p->x, p->y, p->z, p->qw, p->qx, p->qy, p->qz}) out << ',' << Shortest(v);
        }
        for (double v : {g.epsilon, g.gws_volume, g.manip_left, g.manip_right, g.cluster_volume}) {
          out << ',' << Shortest(v);
        }
        for (double v : g.cluster_extents) out << ',' << Shortest(v);
        out << ',' << opt(g.left_candidate) << ',' << opt(g.right_candidate) << ','
            << CandidateKindName(g.left_kind) << ',' << CandidateKindName(g.right_kind) << ','
            << opt(g.rest_pose) << ',' << g.contacts.size() << ',' << CsvField(DumpJson(Json(g.joints))) << '\n';
      });
    }
    if (own_tx) c.Exec("COMMIT");
  } catch (...) {
    if (own_tx) sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  if (!out) Fail("export grasp db '", c.path, "': write failed");
}

}  // namespace bigrasp::db
