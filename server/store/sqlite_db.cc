#include "server/store/sqlite_db.h"

#include <sqlite3.h>

#include <utility>

namespace hxdem::server {

// ---- Statement ---------------------------------------------------------------

Statement::Statement(SqliteDb* db, sqlite3_stmt* stmt, std::string sql, bool* cached_in_use)
    : db_(db), stmt_(stmt), sql_(std::move(sql)), cached_in_use_(cached_in_use) {}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_),
      stmt_(other.stmt_),
      sql_(std::move(other.sql_)),
      bind_error_(other.bind_error_),
      cached_in_use_(other.cached_in_use_) {
  other.stmt_ = nullptr;
  other.cached_in_use_ = nullptr;
}

Statement::~Statement() {
  if (cached_in_use_ == nullptr) {
    sqlite3_finalize(stmt_);  // a no-op for nullptr
    return;
  }
  // Back to the cache: reset, so it holds no read snapshot or lock meanwhile.
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  *cached_in_use_ = false;
}

Statement& Statement::Bind(int index, int64_t value) {
  int rc = sqlite3_bind_int64(stmt_, index, value);
  if (rc != SQLITE_OK && bind_error_ == 0) bind_error_ = rc;
  return *this;
}

Statement& Statement::Bind(int index, std::string_view value) {
  // SQLITE_TRANSIENT: SQLite copies the text, so `value` may die before Step.
  int rc = sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK && bind_error_ == 0) bind_error_ = rc;
  return *this;
}

Statement& Statement::BindNull(int index) {
  int rc = sqlite3_bind_null(stmt_, index);
  if (rc != SQLITE_OK && bind_error_ == 0) bind_error_ = rc;
  return *this;
}

Result<bool> Statement::Step() {
  if (bind_error_ != 0) {
    return Status::Internal("job store " + db_->path() + ": binding a parameter of \"" + sql_ +
                            "\": " + sqlite3_errstr(bind_error_));
  }
  int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return db_->Error("running \"" + sql_ + "\"");
}

Status Statement::Run() {
  for (;;) {
    Result<bool> row = Step();
    if (!row.ok()) return row.status();
    if (!row.value()) return Status::Ok();
  }
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_error_ = 0;
}

int64_t Statement::ColumnInt(int col) const { return sqlite3_column_int64(stmt_, col); }

std::string Statement::ColumnText(int col) const {
  const unsigned char* text = sqlite3_column_text(stmt_, col);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text), sqlite3_column_bytes(stmt_, col));
}

bool Statement::ColumnIsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

// ---- SqliteDb ----------------------------------------------------------------

Result<std::unique_ptr<SqliteDb>> SqliteDb::Open(const std::string& path, const std::string& vfs) {
  sqlite3* handle = nullptr;
  // NOMUTEX: JobStore's own mutex already serialises every use of the connection.
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  int rc = sqlite3_open_v2(path.c_str(), &handle, flags, vfs.empty() ? nullptr : vfs.c_str());
  if (rc != SQLITE_OK) {
    std::string msg = handle != nullptr ? sqlite3_errmsg(handle) : sqlite3_errstr(rc);
    sqlite3_close(handle);
    return Status::Internal("job store " + path + ": cannot open the database: " + msg +
                            "; check that the directory exists and is writable");
  }
  sqlite3_extended_result_codes(handle, 1);
  return std::unique_ptr<SqliteDb>(new SqliteDb(handle, path));
}

SqliteDb::~SqliteDb() {
  for (auto& [sql, cached] : cache_) sqlite3_finalize(cached.stmt);
  // close_v2 defers the close until any straggling statement is finalised, so a
  // leaked Statement cannot make the close fail silently.
  sqlite3_close_v2(db_);
}

Status SqliteDb::Exec(const std::string& sql) {
  char* err = nullptr;
  int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  if (rc == SQLITE_OK) return Status::Ok();
  std::string msg = err != nullptr ? err : sqlite3_errstr(rc);
  sqlite3_free(err);
  return Status::Internal("job store " + path_ + ": running \"" + sql + "\": " + msg);
}

Result<Statement> SqliteDb::Prepare(const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) return Error("preparing \"" + sql + "\"");
  return Statement(this, stmt, sql);
}

Result<Statement> SqliteDb::PrepareCached(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) {
    sqlite3_stmt* stmt = nullptr;
    // PERSISTENT: SQLite's hint that the statement is kept and reused.
    int rc = sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT, &stmt,
                                nullptr);
    if (rc != SQLITE_OK) return Error("preparing \"" + sql + "\"");
    it = cache_.emplace(sql, CachedStatement{stmt, false}).first;
  }
  if (it->second.in_use) return Prepare(sql);
  it->second.in_use = true;
  return Statement(this, it->second.stmt, sql, &it->second.in_use);
}

Status SqliteDb::ExecCached(const std::string& sql) {
  Result<Statement> stmt = PrepareCached(sql);
  if (!stmt.ok()) return stmt.status();
  return stmt->Run();
}

Result<int64_t> SqliteDb::QueryInt(const std::string& sql) {
  Result<Statement> stmt = PrepareCached(sql);
  if (!stmt.ok()) return stmt.status();
  Result<bool> row = stmt->Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return Status::Internal("job store " + path_ + ": \"" + sql + "\" returned no row");
  return stmt->ColumnInt(0);
}

Status SqliteDb::Error(std::string_view what) const {
  return Status::Internal("job store " + path_ + ": " + std::string(what) + ": " + sqlite3_errmsg(db_) +
                          " (SQLite code " + std::to_string(sqlite3_extended_errcode(db_)) + ")");
}

int SqliteDb::last_error_code() const { return sqlite3_extended_errcode(db_); }

bool SqliteDb::last_error_is_unique_violation() const {
  int code = sqlite3_extended_errcode(db_);
  return code == SQLITE_CONSTRAINT_UNIQUE || code == SQLITE_CONSTRAINT_PRIMARYKEY;
}

int64_t SqliteDb::changes() const { return sqlite3_changes64(db_); }

// ---- Transaction -------------------------------------------------------------

Result<Transaction> Transaction::Begin(SqliteDb* db, Kind kind) {
  Status s = db->ExecCached(kind == Kind::kWrite ? "BEGIN IMMEDIATE" : "BEGIN");
  if (!s.ok()) return s;
  return Transaction(db);
}

Transaction::~Transaction() {
  // A failed ROLLBACK leaves nothing better to do: SQLite has already rolled the
  // transaction back itself when the failure was an I/O error.
  if (open_) (void)db_->ExecCached("ROLLBACK");
}

Status Transaction::Commit() {
  Status s = db_->ExecCached("COMMIT");
  // After a failed COMMIT the transaction may still be open (e.g. SQLITE_BUSY);
  // the destructor then rolls it back so the connection is usable again.
  if (s.ok()) open_ = false;
  return s;
}

}  // namespace hxdem::server
