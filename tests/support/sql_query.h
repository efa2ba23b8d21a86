// One value of a test's SQL query on a study database (the tests that read the tables behind the
// store's API, to count rows against an independent reference).
#pragma once

#include <sqlite3.h>

#include <string>

#include <gtest/gtest.h>

namespace slb::testing {

/// The first column of the first row of `sql` as a double; `if_none` when there is no row (a
/// statement that does not prepare is a test failure).
inline double QueryDouble(sqlite3* db, const std::string& sql, double if_none) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
  double v = if_none;
  if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_double(st, 0);
  sqlite3_finalize(st);
  return v;
}

/// The same as text; "" when there is no row or the value is NULL.
inline std::string QueryText(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
  std::string v;
  if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0) != nullptr) {
    v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  }
  sqlite3_finalize(st);
  return v;
}

}  // namespace slb::testing
