#include "store/sqlite.h"

#include <sqlite3.h>

#include <cmath>
#include <limits>

#include "common/error.h"
#include "store/verify.h"

namespace slb::store {

std::string RecoveryHint(const std::string& path) {
  // .dump reads through SQLite's normal path and keeps going past an unreadable table (it then
  // ends its script with "ROLLBACK; -- due to errors"). `.recover` saves more but needs
  // SQLITE_ENABLE_DBPAGE_VTAB, which Debian 12's sqlite3 3.40 shell lacks (it fails there with
  // "SQL logic error"); checked on this machine.
  return "the file was not changed; to save what is readable without touching it, run `sqlite3 -readonly '" + path +
         "' .dump > '" + path + ".sql'` (a last line \"ROLLBACK; -- due to errors\" means some rows could not be "
         "read: make it \"COMMIT;\" to keep the others), then `sqlite3 '" + path + ".recovered.db' < '" + path +
         ".sql'`, and check the copy (a sqlite3 shell built with .recover can save more)";
}

std::string CorruptMessage(const std::string& path, const std::string& detail) {
  return path + ": the database is corrupt (" + detail + "); refusing to read or write it: " + RecoveryHint(path);
}

Connection::Connection(const std::string& path, int flags) : Connection(path, flags, path) {}

Connection::Connection(const std::string& filename, int flags, const std::string& path) : path_(path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(filename.c_str(), &raw, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  db_.reset(raw);  // sqlite3_open_v2 may return a handle even on failure; it must be closed.
  if (rc != SQLITE_OK) {
    const std::string reason = raw != nullptr ? sqlite3_errmsg(raw) : sqlite3_errstr(rc);
    throw SqliteError(path_ + ": cannot open database: " + reason, rc);
  }
  sqlite3_extended_result_codes(raw, 1);
}

void Connection::Closer::operator()(sqlite3* db) const { sqlite3_close_v2(db); }

Connection::~Connection() {
  db_.reset();  // closes the connection (the last one checkpoints the WAL) before the note
  if (verified_on_close_) RecordVerified(path_, &lock_);
}

void Connection::SetBusyTimeout(int ms) { sqlite3_busy_timeout(db_.get(), ms); }

void Connection::ReleaseLock() {
  if (!lock_.held()) return;
  lock_ = FileLock();  // closing the descriptor releases the flock
  lock_released_ = true;
}

void Connection::RetakeLock() {
  if (!lock_released_) return;
  lock_ = FileLock::Acquire(path_, LockPathFor(path_));
  lock_released_ = false;
}

void Connection::Exec(std::string_view sql, std::string_view what) {
  const std::string text(sql);
  const int rc = sqlite3_exec(db_.get(), text.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) Fail(what, rc);
}

void Connection::Fail(std::string_view what, int rc) const {
  std::string message = path_ + ": " + std::string(what) + " failed: ";
  const int primary = rc & 0xff;
  if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED) {
    message += "the database is locked by another connection or process (" +
               std::string(sqlite3_errstr(rc)) + ")";
  } else if (primary == SQLITE_NOTADB) {
    message += "the file is not an SQLite database";
  } else if (primary == SQLITE_FULL) {
    message += "disk full (" + std::string(sqlite3_errmsg(db_.get())) + ")";
  } else {
    message += sqlite3_errmsg(db_.get());
  }
  message += " [SQLite code " + std::to_string(rc) + "]";
  if (primary == SQLITE_CORRUPT || primary == SQLITE_NOTADB) {
    message += "; the database is corrupt: " + RecoveryHint(path_);
  }
  throw SqliteError(message, rc);
}

int64_t Connection::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_.get()); }
int64_t Connection::Changes() const { return sqlite3_changes64(db_.get()); }

Statement::Statement(Connection* connection, std::string_view sql)
    : connection_(connection), sql_(sql) {
  sqlite3_stmt* raw = nullptr;
  const int rc = sqlite3_prepare_v3(connection_->handle(), sql_.data(), static_cast<int>(sql_.size()),
                                    SQLITE_PREPARE_PERSISTENT, &raw, nullptr);
  stmt_.reset(raw);
  if (rc != SQLITE_OK) connection_->Fail("prepare \"" + sql_ + "\"", rc);
}

void Statement::Finalizer::operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }

void Statement::Check(int rc, std::string_view what) const {
  if (rc != SQLITE_OK) connection_->Fail(std::string(what) + " for \"" + sql_ + "\"", rc);
}

void Statement::Bind(int index, int64_t value) {
  Check(sqlite3_bind_int64(stmt_.get(), index, value), "bind");
}
void Statement::Bind(int index, double value) {
  Check(sqlite3_bind_double(stmt_.get(), index, value), "bind");
}
void Statement::Bind(int index, std::string_view value) {
  Check(sqlite3_bind_text64(stmt_.get(), index, value.data(), value.size(), SQLITE_TRANSIENT,
                            SQLITE_UTF8),
        "bind");
}
void Statement::BindNull(int index) { Check(sqlite3_bind_null(stmt_.get(), index), "bind"); }

bool Statement::Step() {
  const int rc = sqlite3_step(stmt_.get());
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const int code = sqlite3_extended_errcode(connection_->handle());
  sqlite3_reset(stmt_.get());
  connection_->Fail("\"" + sql_ + "\"", code);
}

void Statement::Run() {
  while (Step()) {
  }
  Reset();
}

int Statement::RunAllowingConstraint() {
  int rc = sqlite3_step(stmt_.get());
  while (rc == SQLITE_ROW) rc = sqlite3_step(stmt_.get());
  if (rc == SQLITE_DONE) {
    sqlite3_reset(stmt_.get());
    return SQLITE_OK;
  }
  const int code = sqlite3_extended_errcode(connection_->handle());
  sqlite3_reset(stmt_.get());
  if ((code & 0xff) == SQLITE_CONSTRAINT) return code;
  connection_->Fail("\"" + sql_ + "\"", code);
}

void Statement::Reset() {
  sqlite3_reset(stmt_.get());  // the error of a failed step was reported by Step()
  sqlite3_clear_bindings(stmt_.get());
}

bool Statement::IsNull(int column) const {
  return sqlite3_column_type(stmt_.get(), column) == SQLITE_NULL;
}
int64_t Statement::ColumnInt64(int column) const {
  return sqlite3_column_int64(stmt_.get(), column);
}
double Statement::ColumnDouble(int column) const {
  if (IsNull(column)) return std::numeric_limits<double>::quiet_NaN();
  return sqlite3_column_double(stmt_.get(), column);
}
std::string Statement::ColumnText(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_.get(), column);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text),
                     static_cast<std::size_t>(sqlite3_column_bytes(stmt_.get(), column)));
}
std::optional<int64_t> Statement::ColumnOptionalInt64(int column) const {
  if (IsNull(column)) return std::nullopt;
  return ColumnInt64(column);
}
std::optional<double> Statement::ColumnOptionalDouble(int column) const {
  if (IsNull(column)) return std::nullopt;
  return sqlite3_column_double(stmt_.get(), column);
}
std::optional<std::string> Statement::ColumnOptionalText(int column) const {
  if (IsNull(column)) return std::nullopt;
  return ColumnText(column);
}

Transaction::Transaction(Connection* connection) : connection_(connection) {
  connection_->Exec("BEGIN IMMEDIATE", "begin transaction");
  open_ = true;
}

Transaction::~Transaction() {
  if (open_) sqlite3_exec(connection_->handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::Commit() {
  connection_->Exec("COMMIT", "commit transaction");
  open_ = false;
}

}  // namespace slb::store
