// GraspDb's connection: opening (or creating) a grasp database file, creating the schema from the
// embedded schemas/grasp_db.sql, checking that an existing file is a bigrasp database of this
// schema version (migrating older versions in place through grasp_db_migrate.cc), the connection
// settings (16 KiB pages for a new file, WAL, synchronous=NORMAL, foreign keys, busy timeout,
// triggers off: GraspDb maintains the R*Tree itself) and Transaction(). The other jobs
// of GraspDb live in the grasp_db_*.cc files listed in db/grasp_db_internal.h.
#include "db/grasp_db.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>

#include "core/error.h"
#include "db/grasp_db_internal.h"
#include "db/grasp_db_schema.h"  // generated from schemas/grasp_db.sql
#include "db/sqlite_stmt.h"

namespace bigrasp::db {

using detail::Conn;
using detail::kApplicationId;
using detail::MigrateToCurrent;
using detail::Stmt;

namespace {

// The page size of a new file. A schema-4 grasp row is ~850 bytes (12 contacts, 20 joints): 4 KiB
// pages hold 4 of them and leave ~17% of every page empty; 16 KiB pages hold 19 (~1% left). Bigger
// pages cost more WAL bytes per small commit (a page is written whole): docs/bench/db.md.
constexpr int kPageSize = 16384;

bool FileExists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace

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
  const bool created = mode == OpenMode::kCreate && !FileExists(path);
  int flags = SQLITE_OPEN_NOMUTEX;
  if (mode == OpenMode::kReadOnly) {
    flags |= SQLITE_OPEN_READONLY;
  } else {
    flags |= SQLITE_OPEN_READWRITE;
    if (mode == OpenMode::kCreate) flags |= SQLITE_OPEN_CREATE;
  }
  if (sqlite3_open_v2(path.c_str(), &c.db, flags, nullptr) != SQLITE_OK) c.ThrowSqlite();
  sqlite3_busy_timeout(c.db, 30000);
  // This connection maintains the R*Tree itself (InsertGrasps, after a batch's rows): the schema's
  // triggers stay for every other writer, but fired per row they cost ~3x the R*Tree insert (each
  // row's statement savepoint resets the R*Tree module's node blob handle). GraspDb never updates
  // p_OC nor deletes a grasp, so only the insert trigger's work needs doing (docs/database.md).
  if (sqlite3_db_config(c.db, SQLITE_DBCONFIG_ENABLE_TRIGGER, 0, nullptr) != SQLITE_OK) c.ThrowSqlite();

  auto pragma_int = [&](const char* sql) {
    Stmt s(c, sql);
    return s.Step() ? s.Int(0) : int64_t{0};
  };
  auto table_count = [&] { return pragma_int("SELECT count(*) FROM sqlite_master"); };
  int64_t app_id = pragma_int("PRAGMA application_id");  // first read: NOTADB / CORRUPT show here
  int64_t version = pragma_int("PRAGMA user_version");
  if (mode == OpenMode::kCreate && app_id == 0 && version == 0 && table_count() == 0) {
    try {
      // Before WAL mode, which fixes the page size of the file (docs/database.md, "Page size").
      c.Exec(StrCat("PRAGMA page_size = ", kPageSize).c_str());
      c.Exec("PRAGMA journal_mode = WAL");
      c.Exec("BEGIN IMMEDIATE");
      try {
        if (table_count() == 0) c.Exec(kGraspDbSchemaSql);  // re-checked under the write lock
        c.Exec("COMMIT");
      } catch (...) {
        sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
      }
    } catch (const StorageError&) {
      // Disk full or file size limit while creating: a file this Open created holds no schema, so
      // it is removed (with its -wal and -shm) rather than left as a foreign-looking empty database.
      if (created) {
        sqlite3_close_v2(c.db);
        c.db = nullptr;
        for (const char* ext : {"", "-wal", "-shm"}) ::unlink((path + ext).c_str());
      }
      throw;
    }
    app_id = pragma_int("PRAGMA application_id");
    version = pragma_int("PRAGMA user_version");
  }
  if (app_id != kApplicationId) {
    c.Throw(StrCat("not a bigrasp database (user_version ", version, ", expected ",
                           kGraspDbSchemaVersion, ")"));
  }
  static_assert(kGraspDbSchemaVersion == 7, "add the migration from the previous schema version");
  impl->version_at_open = static_cast<int>(version);
  if (version >= 1 && version < kGraspDbSchemaVersion && mode != OpenMode::kReadOnly) {
    MigrateToCurrent(c);
    version = pragma_int("PRAGMA user_version");
  }
  if (version >= 1 && version < kGraspDbSchemaVersion) {
    c.Throw(StrCat("schema version ", version, " is older than this bigrasp's ", kGraspDbSchemaVersion,
                "; migrate it in place with 'bigrasp db migrate ", path,
                "' (any plan into it does the same)"));
  }
  if (version > kGraspDbSchemaVersion) {  // checked before any write: the file stays as it is
    Fail("database '", path, "' has schema version ", version, ", newer than this bigrasp's ", kGraspDbSchemaVersion,
         "; use a newer bigrasp");
  }
  if (version != kGraspDbSchemaVersion) {
    c.Throw(StrCat("schema version ", version, " is not supported (expected ",
                           kGraspDbSchemaVersion, "); written by another bigrasp version"));
  }
  {
    Stmt s(c, "SELECT count(*) FROM sqlite_master WHERE type IN ('table', 'index', 'trigger')");
    s.Step();  // reads every schema page
    for (const char* table : {"robots", "objects", "runs", "run_object_stats", "grasps", "grasps_coa_rtree",
                              "rest_poses"}) {
      Stmt t(c, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
      t.Bind(1, table);
      if (!t.Step()) c.Throw(StrCat("not a bigrasp database (missing table '", table, "')"));
    }
  }
  if (mode != OpenMode::kReadOnly) {
    Stmt s(c, "PRAGMA journal_mode = WAL");
    if (!s.Step() || s.Text(0) != "wal") c.Throw("cannot switch to WAL journal mode");
    // A reader holding a snapshot stops the WAL from restarting, so it grows by what is committed
    // meanwhile; after the next checkpoint that gets past it, the file is truncated back to 64 MiB
    // (SQLite keeps it at its largest size otherwise, until the last connection closes).
    Stmt limit(c, "PRAGMA journal_size_limit = 67108864");
    limit.Step();
    // SQLite checkpoints the WAL after 1000 pages by default: 4 MiB of 4 KiB pages, 16 MiB of the
    // 16 KiB pages new files have since schema 4. Keep it at 4 MiB whatever the page size.
    const int64_t page = pragma_int("PRAGMA page_size");
    c.Exec(StrCat("PRAGMA wal_autocheckpoint = ", std::max<int64_t>(1, (int64_t{4} << 20) / std::max<int64_t>(page, 512)))
               .c_str());
  }
  c.Exec("PRAGMA synchronous = NORMAL");
  c.Exec("PRAGMA foreign_keys = ON");
  // Page cache of up to 64 MiB per connection (SQLite's default is 2 MiB): an online query reads
  // the rows of one object (5000 grasps are ~4 MiB of pages at schema 4), and with the default
  // cache every query read them again from the OS through pread (a quarter of its time). Pages
  // are cached only as read; the cache is dropped when another connection commits.
  c.Exec("PRAGMA cache_size = -65536");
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
    impl_->ForgetNames();  // they may name rows the rollback removed
    throw;
  }
}

void GraspDb::ReadSnapshot(const std::function<void()>& body) const {
  Conn& c = impl_->c;
  if (sqlite3_get_autocommit(c.db) == 0) {  // already in a transaction: its snapshot
    body();
    return;
  }
  c.Exec("BEGIN");  // deferred: the snapshot starts at the first read
  try {
    body();
  } catch (...) {
    sqlite3_exec(c.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  c.Exec("COMMIT");
}

}  // namespace bigrasp::db
