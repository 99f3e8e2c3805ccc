// GraspDb's in-place schema migrations, run by GraspDb::Open for kCreate / kReadWrite: version 1 -> 2
// (the objects table rebuilt for its new status CHECK) and 2 -> 3 (grasps gain left_kind, right_kind
// and rest_pose; the rest_poses table). Each runs in one transaction, takes its table definitions
// from the embedded current schema so that a migrated file reads like a new one, and re-reads the
// version under the write lock (another process may migrate the same file concurrently).
#include <cstring>
#include <string>

#include "core/error.h"
#include "db/grasp_db_internal.h"
#include "db/grasp_db_schema.h"  // generated from schemas/grasp_db.sql
#include "db/sqlite_stmt.h"

namespace bigrasp::db::detail {

namespace {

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

// The CREATE TABLE statement of `table` in the embedded schema.
std::string CurrentTableSql(const char* table) {
  const std::string schema = kGraspDbSchemaSql;
  const std::string head = Cat("CREATE TABLE ", table, " (");
  const size_t a = schema.find(head);
  const size_t b = a == std::string::npos ? a : schema.find("\n);", a);
  BIGRASP_CHECK(b != std::string::npos, "the embedded schema defines no such table");
  return schema.substr(a, b + 3 - a);
}

}  // namespace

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

}  // namespace bigrasp::db::detail
