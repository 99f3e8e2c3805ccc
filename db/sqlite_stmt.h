// Private to bigrasp_db: a thin RAII layer over sqlite3 statements. Every value is bound, never
// spliced into SQL text. Not installed; not included by public headers.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>

#include "core/error.h"

namespace bigrasp::db::detail {

/// A connection plus what error messages need: "<op> '<path>': <sqlite message>".
struct Conn {
  sqlite3* db = nullptr;
  std::string path;
  const char* op = "grasp db";  // current operation, set by OpScope

  [[noreturn]] void Throw(const std::string& what) const { Fail(op, " '", path, "': ", what); }
  [[noreturn]] void ThrowSqlite() const { Throw(db ? sqlite3_errmsg(db) : "out of memory"); }
  void Exec(const char* sql) const {
    char* msg = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &msg) != SQLITE_OK) {
      std::string m = msg ? msg : sqlite3_errmsg(db);
      sqlite3_free(msg);
      Throw(m);
    }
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
  Stmt& BindNull(int i) { return Check(sqlite3_bind_null(s_, i)); }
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
