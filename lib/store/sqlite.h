// Thin RAII layer over the SQLite C API (in the style of SQLiteCpp, our own code):
//  - Connection: owns the sqlite3* (unique_ptr with a deleter), knows its file name for messages.
//  - Statement: prepared once, then bind -> step -> reset as often as needed; typed column getters.
//  - Transaction: BEGIN on construction, ROLLBACK in the destructor unless Commit() was called.
// Every failure throws SqliteError (an slb::Error) naming the database file, what was attempted
// and SQLite's reason, and carrying SQLite's result code (the Recorder retries SQLITE_BUSY).
//
// This header is lib/store's own: nothing outside lib/store (and tests/store) includes it. The
// rest of the toolkit talks to a study through Database, the sample_io functions and Recorder.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "common/error.h"
#include "store/file_lock.h"

struct sqlite3;
struct sqlite3_stmt;

namespace slb::store {

/// A failed SQLite call: the message names the file and the step; code() is SQLite's extended
/// result code (code() & 0xff is the primary one, e.g. SQLITE_BUSY = 5, SQLITE_CORRUPT = 11).
class SqliteError : public Error {
 public:
  SqliteError(const std::string& message, int code) : Error(message), code_(code) {}
  int code() const { return code_; }
  int primary() const { return code_ & 0xff; }
  /// SQLITE_BUSY or SQLITE_LOCKED: another connection holds a lock; trying again may succeed.
  bool busy() const { return primary() == 5 || primary() == 6; }
  /// SQLITE_FULL (13), SQLITE_IOERR (10), SQLITE_NOMEM (7): the environment failed, not the input.
  int exit_code() const override {
    return primary() == 13 || primary() == 10 || primary() == 7 ? kExitEnvironment : kExitBadInput;
  }

 private:
  int code_;
};

/// What to do with a file SQLite calls corrupt: the read-only recovery (the file is not touched).
std::string RecoveryHint(const std::string& path);
/// "<path>: the database is corrupt (<detail>); refusing to read or write it: <RecoveryHint>".
std::string CorruptMessage(const std::string& path, const std::string& detail);

/// An open SQLite connection. Not copyable, not movable (statements keep a reference to it).
class Connection {
 public:
  /// Opens `path` with the sqlite3_open_v2 `flags` (SQLITE_OPEN_*). Throws slb::Error on failure.
  Connection(const std::string& path, int flags);
  /// Opens `filename` (a "file:" URI with SQLITE_OPEN_URI) and names it `path` in messages.
  Connection(const std::string& filename, int flags, const std::string& path);
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  sqlite3* handle() const { return db_.get(); }
  const std::string& path() const { return path_; }

  /// Runs one or more SQL statements that return no rows of interest. `what` names the step in
  /// the error message ("create schema", "set WAL mode", ...).
  void Exec(std::string_view sql, std::string_view what);

  /// Throws SqliteError "<path>: <what> failed: <sqlite message> [SQLite code N]" for result `rc`
  /// (for a corrupt file with the read-only recovery of RecoveryHint).
  [[noreturn]] void Fail(std::string_view what, int rc) const;

  /// How long a statement waits for a lock another connection holds before SQLITE_BUSY, ms.
  void SetBusyTimeout(int ms);

  int64_t LastInsertRowId() const;
  /// Rows changed by the last INSERT/UPDATE/DELETE.
  int64_t Changes() const;

  /// Keeps the file's writer lock for as long as this connection is open (released after the
  /// connection is closed).
  void AdoptLock(FileLock lock) { lock_ = std::move(lock); }
  bool holds_lock() const { return lock_.held(); }
  /// Lets the writer lock go while this connection stays open (a session between its trials), and
  /// takes it back (throws slb::Error naming the holder when another writer has it meanwhile).
  /// Both do nothing for a connection that held no lock.
  void ReleaseLock();
  void RetakeLock();
  /// When this connection has closed (the last one of the process, so SQLite has checkpointed),
  /// write the file's fingerprint into its lock file as verified (verify.h): a writer that opened
  /// a verified file leaves it verified. Only for a connection that holds the writer lock.
  void MarkVerifiedOnClose() { verified_on_close_ = lock_.held(); }
  ~Connection();

 private:
  struct Closer {
    void operator()(sqlite3* db) const;
  };
  std::string path_;
  FileLock lock_;  // declared before db_: destroyed after the connection closes
  std::unique_ptr<sqlite3, Closer> db_;
  bool verified_on_close_{false};
  bool lock_released_{false};
};

/// A prepared statement. Parameter indices are 1-based, column indices 0-based (as in SQLite).
class Statement {
 public:
  Statement(Connection* connection, std::string_view sql);
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void Bind(int index, int64_t value);
  void Bind(int index, int value) { Bind(index, static_cast<int64_t>(value)); }
  void Bind(int index, bool value) { Bind(index, static_cast<int64_t>(value ? 1 : 0)); }
  /// A non-finite double is stored as NULL by SQLite; callers that care bind NULL explicitly.
  void Bind(int index, double value);
  void Bind(int index, std::string_view value);
  void Bind(int index, const char* value) { Bind(index, std::string_view(value)); }
  void Bind(int index, const std::string& value) { Bind(index, std::string_view(value)); }
  void BindNull(int index);
  template <typename T>
  void Bind(int index, const std::optional<T>& value) {
    if (value) {
      Bind(index, *value);
    } else {
      BindNull(index);
    }
  }

  /// Advances: true if a row is available, false when the statement is done. Throws on error.
  bool Step();
  /// Steps a statement that returns no rows, then resets it.
  void Run();
  /// Like Step() but returns the SQLite result code instead of throwing for constraint
  /// violations (SQLITE_CONSTRAINT*); other errors still throw. Resets the statement.
  int RunAllowingConstraint();
  /// Resets the statement for the next execution and clears its bindings.
  void Reset();

  bool IsNull(int column) const;
  int64_t ColumnInt64(int column) const;
  int ColumnInt(int column) const { return static_cast<int>(ColumnInt64(column)); }
  /// NULL reads as NaN (used for occluded marker coordinates).
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  std::optional<int64_t> ColumnOptionalInt64(int column) const;
  std::optional<double> ColumnOptionalDouble(int column) const;
  std::optional<std::string> ColumnOptionalText(int column) const;

  const std::string& sql() const { return sql_; }

 private:
  struct Finalizer {
    void operator()(sqlite3_stmt* stmt) const;
  };
  void Check(int rc, std::string_view what) const;
  Connection* connection_;
  std::string sql_;
  std::unique_ptr<sqlite3_stmt, Finalizer> stmt_;
};

/// Resets a statement when the scope ends, so no SELECT keeps a read transaction open.
class ScopedReset {
 public:
  explicit ScopedReset(Statement* s) : s_(s) {}
  ScopedReset(const ScopedReset&) = delete;
  ScopedReset& operator=(const ScopedReset&) = delete;
  ~ScopedReset() { s_->Reset(); }

 private:
  Statement* s_;
};

/// BEGIN IMMEDIATE (takes the write lock now, so a busy database fails here, not halfway through)
/// on construction; ROLLBACK in the destructor unless Commit() succeeded.
class Transaction {
 public:
  explicit Transaction(Connection* connection);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void Commit();

 private:
  Connection* connection_;
  bool open_{false};
};

}  // namespace slb::store
