// A thin RAII layer over the SQLite C API: a connection, prepared statements and
// write transactions, every failure turned into an hxdem::Status whose message
// names the database path, what was being done and sqlite3_errmsg.
//
// Thread safety: none. SqliteDb and its Statements belong to one thread at a time;
// JobStore serialises access with its own mutex.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>

#include "hxdem/common/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace hxdem::server {

class SqliteDb;

// A prepared statement. Bind indices start at 1, column indices at 0 (as in SQLite).
// One from SqliteDb::Prepare is finalised when it goes; one from PrepareCached
// is only reset (bindings cleared) and returned to the connection's cache.
class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  ~Statement();

  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, std::string_view value);
  Statement& Bind(int index, const char* value) { return Bind(index, std::string_view(value)); }
  Statement& BindNull(int index);

  // Runs one step: true when a row is available, false when the statement is done.
  Result<bool> Step();
  // Steps to completion, ignoring rows; for INSERT/UPDATE/DELETE.
  Status Run();
  // Clears the bindings' effect so the statement can run again with new ones.
  void Reset();

  int64_t ColumnInt(int col) const;
  std::string ColumnText(int col) const;  // "" for NULL
  bool ColumnIsNull(int col) const;

 private:
  friend class SqliteDb;
  Statement(SqliteDb* db, sqlite3_stmt* stmt, std::string sql, bool* cached_in_use = nullptr);

  SqliteDb* db_;
  sqlite3_stmt* stmt_;
  std::string sql_;     // for error messages
  int bind_error_ = 0;  // first failing sqlite3_bind_* result, reported by Step
  // PrepareCached: the cache entry's "handed out" flag, cleared on destruction
  // (the statement is then reset, not finalised); nullptr: owned.
  bool* cached_in_use_ = nullptr;
};

class SqliteDb {
 public:
  // Opens (creating if needed) the database file `path` read-write.
  // `vfs`: a registered SQLite VFS name, "" for the default.
  static Result<std::unique_ptr<SqliteDb>> Open(const std::string& path, const std::string& vfs = "");
  ~SqliteDb();
  SqliteDb(const SqliteDb&) = delete;
  SqliteDb& operator=(const SqliteDb&) = delete;

  // Runs one or more statements that return no rows of interest.
  Status Exec(const std::string& sql);
  // Runs one statement that returns no rows, prepared once per connection
  // (PrepareCached); for the statements every transaction runs (BEGIN, COMMIT).
  Status ExecCached(const std::string& sql);
  Result<Statement> Prepare(const std::string& sql);
  // The statement for `sql`, prepared on first use and kept for the
  // connection's lifetime: a statement run for every job (an INSERT, a
  // lookup by id) costs its SQL compilation once, not per call. For fixed
  // SQL text only (the cache is never pruned); SQL built from a request's
  // filters goes through Prepare. A nested use of the same SQL while the
  // cached one is handed out gets a fresh, owned statement.
  Result<Statement> PrepareCached(const std::string& sql);
  // Statements PrepareCached holds (tests).
  size_t cached_statements() const { return cache_.size(); }
  // One integer from a query that returns one row (e.g. a PRAGMA).
  Result<int64_t> QueryInt(const std::string& sql);

  // kInternal: "job store <path>: <what>: <sqlite3_errmsg> (<extended code>)".
  Status Error(std::string_view what) const;
  // Extended result code of the last failed call, e.g. SQLITE_CONSTRAINT_UNIQUE.
  int last_error_code() const;
  // Whether the last failed call broke a UNIQUE or PRIMARY KEY constraint.
  bool last_error_is_unique_violation() const;
  int64_t changes() const;  // rows changed by the last INSERT/UPDATE/DELETE
  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }

 private:
  SqliteDb(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  struct CachedStatement {
    sqlite3_stmt* stmt = nullptr;
    bool in_use = false;  // handed out as a Statement now
  };
  sqlite3* db_;
  std::string path_;
  // PrepareCached's statements by SQL text. Node-based, so an entry (and its
  // in_use flag, which a handed-out Statement points to) never moves.
  std::unordered_map<std::string, CachedStatement> cache_;
};

// A transaction, rolled back on destruction unless Commit() succeeded.
//
// kWrite is BEGIN IMMEDIATE: it takes the database's write lock up front, so two
// writers (threads on other connections, or processes) never both read a row and
// then race to update it, and never hit the lock-upgrade deadlock a deferred
// transaction can meet in WAL mode. kRead is a deferred BEGIN: a consistent
// snapshot across several SELECTs that never blocks writers.
class Transaction {
 public:
  enum class Kind { kRead, kWrite };
  // REQUIRES: `db` has no transaction open.
  static Result<Transaction> Begin(SqliteDb* db, Kind kind);
  Transaction(Transaction&& other) noexcept : db_(other.db_), open_(other.open_) { other.open_ = false; }
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  ~Transaction();
  Status Commit();

 private:
  explicit Transaction(SqliteDb* db) : db_(db) {}
  SqliteDb* db_;
  bool open_ = true;
};

}  // namespace hxdem::server
