// The RAII SQLite layer: statement reuse, transactions that roll back unless committed, errors
// that name the file.
#include "store/sqlite.h"

#include <sqlite3.h>

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "tests/store/test_util.h"

namespace slb::store {
namespace {

int64_t Count(Connection* db) {
  Statement s(db, "SELECT count(*) FROM t");
  EXPECT_TRUE(s.Step());
  return s.ColumnInt64(0);
}

TEST(SqliteTest, StatementIsReusedAcrossBindStepReset) {
  Connection db(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.Exec("CREATE TABLE t(a INTEGER, b REAL, c TEXT)", "create");
  Statement insert(&db, "INSERT INTO t VALUES (?, ?, ?)");
  for (int i = 0; i < 100; ++i) {
    insert.Bind(1, i);
    insert.Bind(2, 0.5 * i);
    insert.Bind(3, std::to_string(i));
    insert.Run();
  }
  EXPECT_EQ(Count(&db), 100);
  Statement sum(&db, "SELECT sum(a), sum(b), max(CAST(c AS INTEGER)) FROM t WHERE a >= ?");
  sum.Bind(1, 90);
  ASSERT_TRUE(sum.Step());
  EXPECT_EQ(sum.ColumnInt64(0), 90 + 91 + 92 + 93 + 94 + 95 + 96 + 97 + 98 + 99);
  EXPECT_DOUBLE_EQ(sum.ColumnDouble(1), 0.5 * (90 + 91 + 92 + 93 + 94 + 95 + 96 + 97 + 98 + 99));
  EXPECT_EQ(sum.ColumnInt64(2), 99);
  sum.Reset();
  sum.Bind(1, 0);
  ASSERT_TRUE(sum.Step());
  EXPECT_EQ(sum.ColumnInt64(0), 99 * 100 / 2);
}

TEST(SqliteTest, NullAndOptionalColumns) {
  Connection db(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.Exec("CREATE TABLE t(a INTEGER, b REAL, c TEXT)", "create");
  Statement insert(&db, "INSERT INTO t VALUES (?, ?, ?)");
  insert.Bind(1, std::optional<int64_t>());
  insert.Bind(2, std::optional<double>());
  insert.Bind(3, std::optional<std::string>());
  insert.Run();
  Statement read(&db, "SELECT a, b, c FROM t");
  ASSERT_TRUE(read.Step());
  EXPECT_FALSE(read.ColumnOptionalInt64(0).has_value());
  EXPECT_FALSE(read.ColumnOptionalDouble(1).has_value());
  EXPECT_TRUE(std::isnan(read.ColumnDouble(1)));
  EXPECT_FALSE(read.ColumnOptionalText(2).has_value());
  EXPECT_FALSE(read.Step());
}

TEST(SqliteTest, TransactionRollsBackUnlessCommitted) {
  testing::TempDir dir;
  Connection db(dir.File("t.db"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.Exec("CREATE TABLE t(a INTEGER)", "create");
  {
    Transaction tx(&db);
    db.Exec("INSERT INTO t VALUES (1)", "insert");
    EXPECT_EQ(Count(&db), 1);
  }  // no Commit: rolled back
  EXPECT_EQ(Count(&db), 0);
  try {
    Transaction tx(&db);
    db.Exec("INSERT INTO t VALUES (2)", "insert");
    throw Error("boom");
  } catch (const Error&) {
  }
  EXPECT_EQ(Count(&db), 0);
  {
    Transaction tx(&db);
    db.Exec("INSERT INTO t VALUES (3)", "insert");
    tx.Commit();
  }
  EXPECT_EQ(Count(&db), 1);
}

TEST(SqliteTest, ErrorsNameTheFileAndTheStep) {
  testing::TempDir dir;
  const std::string path = dir.File("named.db");
  Connection db(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  try {
    db.Exec("CREATE TABLE", "create the broken table");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("create the broken table"), std::string::npos) << what;
  }
  EXPECT_THROW(Statement(&db, "SELECT * FROM no_such_table"), Error);
}

TEST(SqliteTest, ConstraintViolationIsReportedNotThrown) {
  Connection db(":memory:", SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.Exec("CREATE TABLE t(a INTEGER PRIMARY KEY)", "create");
  Statement insert(&db, "INSERT INTO t VALUES (?)");
  insert.Bind(1, 7);
  EXPECT_EQ(insert.RunAllowingConstraint(), SQLITE_OK);
  insert.Bind(1, 7);
  EXPECT_EQ(insert.RunAllowingConstraint() & 0xff, SQLITE_CONSTRAINT);
  insert.Bind(1, 8);
  EXPECT_EQ(insert.RunAllowingConstraint(), SQLITE_OK);
  EXPECT_EQ(Count(&db), 2);
}

}  // namespace
}  // namespace slb::store
