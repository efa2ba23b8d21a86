// Opening and creating databases: the pragmas of a new file, and every kind of file that must be
// refused with a clear error and left byte-for-byte unchanged.
#include "store/schema.h"

#include <sqlite3.h>

#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "model/study.h"
#include "store/database.h"
#include "store/database_access.h"
#include "tests/store/test_util.h"

namespace slb::store {
namespace {

using testing::ReadBytes;
using testing::TempDir;
using testing::WriteBytes;

int64_t QueryInt(Connection* db, const std::string& sql) {
  Statement s(db, sql);
  EXPECT_TRUE(s.Step()) << sql;
  return s.ColumnInt64(0);
}
std::string QueryText(Connection* db, const std::string& sql) {
  Statement s(db, sql);
  EXPECT_TRUE(s.Step()) << sql;
  return s.ColumnText(0);
}

// Expects `open` to throw slb::Error whose message contains the path and `needle`.
template <typename Fn>
void ExpectRefused(Fn open, const std::string& path, const std::string& needle) {
  try {
    open();
    ADD_FAILURE() << "expected " << path << " to be refused";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(SchemaTest, NewDatabaseHasOurIdentityAndPragmas) {
  TempDir dir;
  const std::string path = dir.File("new.db");
  auto db = OpenDatabase(path);
  EXPECT_EQ(QueryInt(db.get(), "PRAGMA application_id"), kApplicationId);
  EXPECT_EQ(QueryInt(db.get(), "PRAGMA user_version"), kSchemaVersion);
  EXPECT_EQ(QueryText(db.get(), "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(QueryInt(db.get(), "PRAGMA synchronous"), 1);  // NORMAL
  EXPECT_EQ(QueryInt(db.get(), "PRAGMA foreign_keys"), 1);
  EXPECT_EQ(QueryText(db.get(), "SELECT value FROM meta WHERE key = 'schema_version'"), "4");
  EXPECT_EQ(QueryText(db.get(), "PRAGMA integrity_check"), "ok");
  db.reset();
  // Reopening an existing database keeps it and sets the per-connection pragmas again.
  auto again = OpenDatabase(path);
  EXPECT_EQ(QueryInt(again.get(), "PRAGMA foreign_keys"), 1);
  EXPECT_EQ(QueryInt(again.get(), "SELECT count(*) FROM meta"), 6);
  // The Recorder's second connection gets the per-connection pragmas too.
  OpenOptions second;
  second.secondary = true;
  auto recorder = OpenDatabase(path, second);
  EXPECT_EQ(QueryInt(recorder.get(), "PRAGMA synchronous"), 1);  // NORMAL
  EXPECT_EQ(QueryInt(recorder.get(), "PRAGMA foreign_keys"), 1);
  recorder.reset();
  // Read-only open works on it too, and refuses writes.
  OpenOptions ro;
  ro.read_only = true;
  auto reader = OpenDatabase(path, ro);
  EXPECT_THROW(reader->Exec("INSERT INTO meta VALUES ('x', 'y')", "write"), Error);
}

TEST(SchemaTest, EveryTableHasAnIndexOnTrialAndUtime) {
  auto db = OpenDatabase(":memory:");
  for (const char* table : {"mocap_samples", "force_plate_samples", "treadmill_samples",
                            "button_samples", "arm_status_samples", "arm_command_samples",
                            "controller_samples"}) {
    const std::string sql = std::string("SELECT count(*) FROM pragma_index_list('") + table +
                            "') il JOIN pragma_index_info(il.name) ii "
                            "WHERE ii.seqno = 0 AND ii.name = 'trial_id'";
    EXPECT_EQ(QueryInt(db.get(), sql), 1) << table;
  }
}

TEST(SchemaTest, TextFileNamedDbIsRefusedUnchanged) {
  TempDir dir;
  const std::string path = dir.File("notes.db");
  const std::string text = "participant,height\nP01,1.80\nthis is not an SQLite database at all\n";
  WriteBytes(path, text);
  ExpectRefused([&] { OpenDatabase(path); }, path, "file is not a database");
  ExpectRefused([&] { Database database(path); }, path, "file is not a database");
  EXPECT_EQ(ReadBytes(path), text);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
  EXPECT_FALSE(std::filesystem::exists(path + ".lock"));
}

TEST(SchemaTest, ShortGarbageFileIsRefused) {
  TempDir dir;
  const std::string path = dir.File("tiny.db");
  WriteBytes(path, "xyz");
  ExpectRefused([&] { OpenDatabase(path); }, path, "file is not a database");
  EXPECT_EQ(ReadBytes(path), "xyz");
}

TEST(SchemaTest, ForeignSqliteDatabaseIsRefusedUnchanged) {
  TempDir dir;
  const std::string path = dir.File("other.db");
  {
    Connection other(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    other.Exec("CREATE TABLE photos(id INTEGER PRIMARY KEY, name TEXT); "
               "INSERT INTO photos(name) VALUES ('a'), ('b');",
               "create a foreign database");
  }
  const std::string before = ReadBytes(path);
  ExpectRefused([&] { OpenDatabase(path); }, path, "not an slbalance database");
  OpenOptions ro;
  ro.read_only = true;
  ExpectRefused([&] { OpenDatabase(path, ro); }, path, "not an slbalance database");
  EXPECT_EQ(ReadBytes(path), before);
}

TEST(SchemaTest, ForeignApplicationIdIsRefused) {
  TempDir dir;
  const std::string path = dir.File("app.db");
  {
    Connection other(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    other.Exec("PRAGMA application_id = 1234; CREATE TABLE meta(key TEXT, value TEXT);", "create");
  }
  const std::string before = ReadBytes(path);
  ExpectRefused([&] { OpenDatabase(path); }, path, "0x000004D2");
  EXPECT_EQ(ReadBytes(path), before);
}

TEST(SchemaTest, NewerSchemaVersionIsRefusedUnchanged) {
  TempDir dir;
  const std::string path = dir.File("future.db");
  { OpenDatabase(path); }
  {
    Connection raw(path, SQLITE_OPEN_READWRITE);
    raw.Exec("PRAGMA user_version = " + std::to_string(kSchemaVersion + 1), "bump the version");
    raw.Exec("PRAGMA wal_checkpoint(TRUNCATE)", "checkpoint");
  }
  const std::string before = ReadBytes(path);
  ExpectRefused([&] { OpenDatabase(path); }, path, "schema version 5 is newer");
  ExpectRefused([&] { Database database(path); }, path, "schema version 5 is newer");
  EXPECT_EQ(ReadBytes(path), before);
}

TEST(SchemaTest, SecondWriterIsRefusedByTheLockFile) {
  TempDir dir;
  const std::string path = dir.File("locked.db");
  Database first(path);
  first.AddParticipant({"P01", 1.75, 70.0, std::nullopt, std::nullopt, ""});
  const std::string db_before = ReadBytes(path);
  const std::string wal_before = ReadBytes(path + "-wal");
  ExpectRefused([&] { Database second(path); }, path, "locked by another writer");
  ExpectRefused([&] { OpenDatabase(path); }, path, "locked by another writer");
  EXPECT_EQ(ReadBytes(path), db_before);
  EXPECT_EQ(ReadBytes(path + "-wal"), wal_before);
  // Readers are not writers: the analysis may read while a session records.
  OpenOptions ro;
  ro.read_only = true;
  Database reader(path, ro);
  EXPECT_EQ(reader.ListParticipants().size(), 1u);
}

TEST(SchemaTest, DatabaseHeldByAnotherConnectionIsRefusedUnchanged) {
  TempDir dir;
  const std::string path = dir.File("busy.db");
  { Database create(path); }
  {
    Connection raw(path, SQLITE_OPEN_READWRITE);
    raw.Exec("PRAGMA wal_checkpoint(TRUNCATE)", "checkpoint");
  }
  const std::string before = ReadBytes(path);
  Connection holder(path, SQLITE_OPEN_READWRITE);  // e.g. the sqlite3 shell inside BEGIN IMMEDIATE
  holder.Exec("BEGIN IMMEDIATE", "take the write lock");
  OpenOptions quick;
  quick.busy_timeout_ms = 50;
  ExpectRefused([&] { Database db(path, quick); }, path, "BEGIN IMMEDIATE probe");
  holder.Exec("ROLLBACK", "release");
  EXPECT_EQ(ReadBytes(path), before);
  Database now_free(path, quick);  // and it opens once the other writer is done
  EXPECT_EQ(now_free.IntegrityCheck(), "ok");
}

TEST(SchemaTest, LockIsReleasedWhenTheWriterCloses) {
  TempDir dir;
  const std::string path = dir.File("reopen.db");
  { Database first(path); }
  Database second(path);
  EXPECT_EQ(second.IntegrityCheck(), "ok");
}

TEST(SchemaTest, ReadOnlyOpenOfMissingFileCreatesNothing) {
  TempDir dir;
  const std::string path = dir.File("missing.db");
  OpenOptions ro;
  ro.read_only = true;
  ExpectRefused([&] { Database db(path, ro); }, path, "no such database file");
  EXPECT_FALSE(std::filesystem::exists(path));
}

// SCHEMA.md documents every column of every table: each appears as "| `name` |" in the section
// of its table ("### table").
TEST(SchemaTest, SchemaMdDocumentsEveryColumn) {
  std::ifstream in(SLB_STORE_SCHEMA_MD);
  ASSERT_TRUE(in) << SLB_STORE_SCHEMA_MD;
  std::map<std::string, std::set<std::string>> documented;
  std::string line, table;
  const std::regex heading(R"(^### `?([a-z_]+)`?)");
  const std::regex row(R"(^\| `([a-z_0-9]+)`)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, heading)) {
      table = m[1];
    } else if (!table.empty() && std::regex_search(line, m, row)) {
      documented[table].insert(m[1]);
    }
  }
  auto db = OpenDatabase(":memory:");
  Statement tables(db.get(), "SELECT name FROM sqlite_schema WHERE type IN ('table', 'view')");
  int checked = 0;
  while (tables.Step()) {
    const std::string name = tables.ColumnText(0);
    Statement cols(db.get(), "SELECT name FROM pragma_table_info('" + name + "')");
    while (cols.Step()) {
      const std::string col = cols.ColumnText(0);
      EXPECT_TRUE(documented[name].count(col)) << "SCHEMA.md does not document " << name << "." << col;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// SCHEMA.md's trials.status, trials.stop_reason and events.kind rows list every word the study
// vocabulary (model/study.h) writes there, each as `word`.
TEST(SchemaTest, SchemaMdListsEveryWordOfTheVocabulary) {
  std::ifstream in(SLB_STORE_SCHEMA_MD);
  ASSERT_TRUE(in) << SLB_STORE_SCHEMA_MD;
  std::map<std::string, std::string> rows;  // "trials.status" -> its line
  std::string line, table;
  const std::regex heading(R"(^### `?([a-z_]+)`?)");
  const std::regex row(R"(^\| `([a-z_0-9]+)`)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, heading)) {
      table = m[1];
    } else if (!table.empty() && std::regex_search(line, m, row)) {
      rows[table + "." + std::string(m[1])] = line;
    }
  }
  auto expect_listed = [&](const std::string& column, std::string_view word) {
    EXPECT_NE(rows[column].find("`" + std::string(word) + "`"), std::string::npos)
        << "SCHEMA.md " << column << " does not list " << word;
  };
  for (const model::TrialStatus s : model::kTrialStatuses) expect_listed("trials.status", model::TrialStatusName(s));
  for (const model::StopReason r : model::kStopReasons) {
    expect_listed("trials.stop_reason", model::StopReasonName(r));
    expect_listed("events.kind", model::StopReasonName(r));  // a trial's stop is logged under its reason
  }
  for (const model::EventKind k : model::kEventKinds) expect_listed("events.kind", model::EventKindName(k));
}

// The trials table's CHECK constraints take exactly the vocabulary's status and stop-reason words:
// each is stored, a word outside the vocabulary (another spelling included) is refused.
TEST(SchemaTest, TheTrialsChecksTakeTheVocabularysWords) {
  Database db(":memory:");
  db.AddParticipant({"P01", 1.74, 73.7, std::nullopt, std::nullopt, ""});
  const int64_t session = db.CreateSession({"P01", "p", "", "test", "virtual", std::nullopt});
  Connection* raw = DatabaseAccess::ConnectionOf(&db);
  int idx = 0;
  auto insert = [&](std::string_view status, std::optional<std::string_view> reason) {
    Statement s(raw,
                "INSERT INTO trials(session_id, idx, task, condition, repetition, attempt, status, stop_reason, "
                "started_utc) VALUES (?, ?, 'frontal_bow', 'HOnly', 1, 1, ?, ?, 'now')");
    s.Bind(1, session);
    s.Bind(2, idx++);
    s.Bind(3, status);
    if (reason) {
      s.Bind(4, *reason);
    } else {
      s.BindNull(4);
    }
    return s.RunAllowingConstraint() == SQLITE_OK;
  };
  for (const model::TrialStatus t : model::kTrialStatuses) {
    EXPECT_TRUE(insert(model::TrialStatusName(t), std::nullopt)) << model::TrialStatusName(t);
  }
  for (const model::StopReason r : model::kStopReasons) {
    EXPECT_TRUE(insert("completed", model::StopReasonName(r))) << model::StopReasonName(r);
  }
  EXPECT_FALSE(insert("finished", std::nullopt));
  EXPECT_FALSE(insert("Completed", std::nullopt));
  EXPECT_FALSE(insert("completed", "Timeout"));
}

}  // namespace
}  // namespace slb::store
