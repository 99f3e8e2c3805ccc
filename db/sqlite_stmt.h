// Private to bigrasp_db: a thin RAII layer over sqlite3 statements. Every value is bound, never
// spliced into SQL text. Not installed; not included by public headers.
#pragma once

#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "core/error.h"
#include "db/grasp_db.h"

namespace bigrasp::db::detail {

/// A connection plus what error messages need: "<op> '<path>': <sqlite message>".
struct Conn {
  sqlite3* db = nullptr;
  std::string path;
  const char* op = "grasp db";  // current operation, set by OpScope

  [[noreturn]] void Throw(const std::string& what) const { Fail(op, " '", path, "': ", what); }
  /// Throws the connection's last error: StorageError when the storage failed (disk full, file
  /// size limit, I/O error), Error otherwise.
  [[noreturn]] void ThrowSqlite() const { ThrowCode(db ? sqlite3_extended_errcode(db) : SQLITE_NOMEM, ""); }
  void Exec(const char* sql) const {
    char* msg = nullptr;
    const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &msg);
    if (rc != SQLITE_OK) {
      std::string m = msg ? msg : "";
      sqlite3_free(msg);
      ThrowCode(sqlite3_extended_errcode(db), m);
    }
  }

 private:
  // SQLite reports a full disk as SQLITE_FULL (ENOSPC) but a file size limit (RLIMIT_FSIZE, i.e.
  // `ulimit -f`; a quota) as SQLITE_IOERR_WRITE / _SHMSIZE / _TRUNCATE whose errno (EFBIG, EDQUOT)
  // is often overwritten by the calls after the failed write (sqlite3_system_errno() is then 0 or
  // unrelated); so a failed write is also checked against the limit and the free space itself
  // (StorageFull). Both are the storage under the database, named the same way.
  [[noreturn]] void ThrowCode(int ext, const std::string& msg_in) const {
    const std::string msg = !msg_in.empty() ? msg_in : db ? sqlite3_errmsg(db) : "out of memory";
    const int primary = ext & 0xff;
    const int sys = db ? sqlite3_system_errno(db) : 0;
    std::string sqlite = "SQLite: " + msg;
    if (sys != 0 && primary == SQLITE_IOERR) sqlite += StrCat("; ", std::strerror(sys));
    const std::string where = StrCat(op, " '", path, "': ");
    const bool write_failed = ext == SQLITE_IOERR_WRITE || ext == SQLITE_IOERR_SHMSIZE ||
                              ext == SQLITE_IOERR_TRUNCATE || ext == SQLITE_IOERR_SHMMAP;
    if (primary == SQLITE_FULL || (primary == SQLITE_IOERR && (sys == ENOSPC || sys == EFBIG || sys == EDQUOT)))
      throw StorageError(where + "disk full or file size limit reached (" + sqlite + ")");
    if (write_failed) {
      const std::string why = StorageFull(path);
      if (!why.empty()) throw StorageError(where + why + " (" + sqlite + ")");
      throw StorageError(where + "write failed: I/O error (" + sqlite + ")");
    }
    if (primary == SQLITE_IOERR) throw StorageError(where + "I/O error (" + sqlite + ")");
    Throw(msg);
  }
    // After a failed write: "disk full or file size limit reached; <which>" if the process's file
  // size limit is within 64 KiB of the database's, its -wal's or its -shm's size, or the file
  // system holds less than 64 KiB for this user; "" otherwise.
  static std::string StorageFull(const std::string& db_path) {
    constexpr int64_t kSlack = 64 * 1024;  // a write is at most a few pages past the current size
    rlimit lim{};
    if (::getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
      int64_t biggest = 0;
      for (const char* ext : {"", "-wal", "-shm"}) {
        struct stat st {};
        if (::stat((db_path + ext).c_str(), &st) == 0) biggest = std::max<int64_t>(biggest, st.st_size);
      }
      if (biggest + kSlack >= static_cast<int64_t>(lim.rlim_cur))
        return StrCat("disk full or file size limit reached; the file size limit (ulimit -f) is ", lim.rlim_cur,
                      " bytes");
    }
    std::string dir = db_path.substr(0, db_path.find_last_of('/') + 1);
    if (dir.empty()) dir = ".";
    struct statvfs fs {};
    if (::statvfs(dir.c_str(), &fs) == 0 && static_cast<int64_t>(fs.f_bavail) * fs.f_frsize < kSlack)
      return StrCat("disk full or file size limit reached; ", static_cast<int64_t>(fs.f_bavail) * fs.f_frsize,
                    " bytes free");
    return "";
  }
};

/// Sets the operation named in error messages for its lifetime.
class OpScope {
 public:
  OpScope(Conn& c, const char* op) : c_(c), saved_(c.op) { c_.op = op; }
  ~OpScope() { c_.op = saved_; }
  OpScope(const OpScope&) = delete;
  OpScope& operator=(const OpScope&) = delete;

 private:
  Conn& c_;
  const char* saved_;
};

class Stmt {
 public:
  Stmt(const Conn& c, const char* sql) : c_(&c) {
    if (sqlite3_prepare_v2(c.db, sql, -1, &s_, nullptr) != SQLITE_OK) c.ThrowSqlite();
  }
  /// A statement kept for the life of the connection (SQLITE_PREPARE_PERSISTENT).
  struct Persistent {};
  Stmt(const Conn& c, const char* sql, Persistent) : c_(&c) {
    if (sqlite3_prepare_v3(c.db, sql, -1, SQLITE_PREPARE_PERSISTENT, &s_, nullptr) != SQLITE_OK) c.ThrowSqlite();
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  // Parameters are 1-based.
  Stmt& Bind(int i, int64_t v) { return Check(sqlite3_bind_int64(s_, i, v)); }
  Stmt& Bind(int i, int v) { return Check(sqlite3_bind_int64(s_, i, v)); }
  Stmt& Bind(int i, double v) { return Check(sqlite3_bind_double(s_, i, v)); }
  Stmt& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text64(s_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  }
  Stmt& Bind(int i, const char* v) { return Bind(i, std::string(v)); }
  /// Binds a string literal (or other text that outlives the statement's use) without a copy.
  Stmt& BindStaticText(int i, const char* v) { return Check(sqlite3_bind_text(s_, i, v, -1, SQLITE_STATIC)); }
  Stmt& BindNull(int i) { return Check(sqlite3_bind_null(s_, i)); }
  /// Binds n bytes at p WITHOUT a copy (SQLITE_STATIC): they must stay unchanged until the
  /// statement is stepped to its end, reset or re-bound.
  Stmt& BindBlobStatic(int i, const void* p, size_t n) {
    return Check(sqlite3_bind_blob64(s_, i, n == 0 ? "" : p, n, SQLITE_STATIC));
  }
  Stmt& BindBlob(int i, const void* p, size_t n) {
    return Check(sqlite3_bind_blob64(s_, i, n == 0 ? "" : p, n, SQLITE_TRANSIENT));
  }
  template <typename T>
  Stmt& Bind(int i, const std::optional<T>& v) {
    return v ? Bind(i, *v) : BindNull(i);
  }

  /// True if a row is available; false when done. Throws on error.
  bool Step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    c_->ThrowSqlite();
  }
  /// Runs a statement that returns no rows.
  void Run() {
    while (Step()) {
    }
    Reset();
  }
  void Reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }

  // Columns are 0-based.
  int64_t Int(int col) const { return sqlite3_column_int64(s_, col); }
  double Double(int col) const { return sqlite3_column_double(s_, col); }
  std::string Text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s_, col));
    return p ? std::string(p, static_cast<size_t>(sqlite3_column_bytes(s_, col))) : std::string();
  }
  /// The column's text without a copy (nullptr for NULL); valid until the next Step or Reset.
  const char* CText(int col) const { return reinterpret_cast<const char*>(sqlite3_column_text(s_, col)); }
  bool IsNull(int col) const { return sqlite3_column_type(s_, col) == SQLITE_NULL; }
  bool IsBlob(int col) const { return sqlite3_column_type(s_, col) == SQLITE_BLOB; }
  /// The column's bytes without a copy (valid until the next Step or Reset) and their number.
  const unsigned char* BlobData(int col) const {
    return static_cast<const unsigned char*>(sqlite3_column_blob(s_, col));
  }
  size_t BlobSize(int col) const { return static_cast<size_t>(sqlite3_column_bytes(s_, col)); }
  sqlite3_stmt* raw() const { return s_; }
  /// Resets without clearing the bindings (a reused statement that re-binds every parameter).
  void ResetKeepBindings() { sqlite3_reset(s_); }
  bool IsNumber(int col) const {
    const int t = sqlite3_column_type(s_, col);
    return t == SQLITE_FLOAT || t == SQLITE_INTEGER;
  }
  std::optional<int64_t> OptInt(int col) const {
    return IsNull(col) ? std::nullopt : std::optional<int64_t>(Int(col));
  }
  std::optional<std::string> OptText(int col) const {
    return IsNull(col) ? std::nullopt : std::optional<std::string>(Text(col));
  }

 private:
  Stmt& Check(int rc) {
    if (rc != SQLITE_OK) c_->ThrowSqlite();
    return *this;
  }
  const Conn* c_;
  sqlite3_stmt* s_ = nullptr;
};

}  // namespace bigrasp::db::detail
