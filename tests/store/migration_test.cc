// Schema v1 -> v2 on a real v1 file (tests/store/data/study_v1.db, written by slb before the
// 'superseded' status existed): a read-write open copies the file, rebuilds trials and relabels
// exactly the redone attempts; a read-only open reads v1 as it is and changes nothing.
#include "store/migrate.h"

#include <sqlite3.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/error.h"
#include "store/database.h"
#include "store/database_access.h"
#include "store/sample_io.h"
#include "store/schema.h"
#include "tests/store/test_util.h"

namespace slb::store {
namespace {

using testing::ReadBytes;
using testing::TempDir;

const std::string kV1 = std::string(SLB_STORE_DATA_DIR) + "/study_v1.db";

// Rows of `sql` as text (cells joined by '|'), through a raw read-only connection: an oracle that
// shares no code with the store.
std::vector<std::string> RawRows(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::vector<std::string> rows;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << "cannot open " << path;
    sqlite3_close(db);
    return rows;
  }
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql << ": " << sqlite3_errmsg(db);
  while (st != nullptr && sqlite3_step(st) == SQLITE_ROW) {
    std::string row;
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      const unsigned char* text = sqlite3_column_text(st, c);
      row += (c ? "|" : "") + (text ? std::string(reinterpret_cast<const char*>(text)) : std::string("NULL"));
    }
    rows.push_back(row);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

std::string RawOne(const std::string& path, const std::string& sql) {
  const auto rows = RawRows(path, sql);
  return rows.empty() ? "" : rows[0];
}

// Every table's row count, and every row of the small tables: what a migration must keep.
std::map<std::string, std::vector<std::string>> Content(const std::string& path) {
  std::map<std::string, std::vector<std::string>> out;
  for (const char* table : {"mocap_samples", "force_plate_samples", "treadmill_samples", "button_samples",
                            "arm_status_samples", "arm_command_samples", "controller_samples"}) {
    out[table] = RawRows(path, std::string("SELECT trial_id, count(*), total(utime) FROM ") + table +
                                   " GROUP BY trial_id ORDER BY trial_id");
  }
  for (const char* table : {"participants", "sessions", "markers", "events", "analyses", "analysis_results"}) {
    out[table] = RawRows(path, std::string("SELECT * FROM ") + table + " ORDER BY rowid");
  }
  out["trials-but-status"] =
      RawRows(path, "SELECT id, session_id, idx, task, condition, repetition, attempt, stop_reason, duration_s, "
                    "started_utc, ended_utc, start_utime FROM trials ORDER BY id");
  return out;
}

class MigrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(kV1)) << kV1;
    path_ = dir_.File("study.db");
    std::filesystem::copy_file(kV1, path_);
  }
  TempDir dir_;
  std::string path_;
};

TEST_F(MigrationTest, TheV1FileIsWhatItsReadmeSays) {
  EXPECT_EQ(RawOne(kV1, "PRAGMA user_version"), "1");
  EXPECT_EQ(RawOne(kV1, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(RawRows(kV1, "SELECT id, status, stop_reason FROM trials WHERE status = 'aborted' ORDER BY id"),
            (std::vector<std::string>{"1|aborted|timeout", "5|aborted|operator_abort", "8|aborted|timeout"}));
  EXPECT_EQ(RawRows(kV1, "SELECT trial_id FROM events WHERE kind = 'superseded' ORDER BY trial_id"),
            (std::vector<std::string>{"1", "8"}));
}

TEST_F(MigrationTest, ReadWriteOpenCopiesThenMigrates) {
  const auto before = Content(path_);
  const std::string bytes_before = ReadBytes(path_);
  ::testing::internal::CaptureStderr();
  { Database db(path_); }
  const std::string said = ::testing::internal::GetCapturedStderr();
  const std::string backup = path_ + ".v1.bak";
  EXPECT_NE(said.find(path_ + ": schema version 1 -> 4"), std::string::npos) << said;
  EXPECT_NE(said.find("stream digests of 9 trial(s)"), std::string::npos) << said;
  EXPECT_NE(said.find("2 trial(s) relabelled"), std::string::npos) << said;
  EXPECT_NE(said.find("copied to " + backup), std::string::npos) << said;

  // The copy is the v1 database, whole.
  ASSERT_TRUE(std::filesystem::exists(backup));
  EXPECT_EQ(RawOne(backup, "PRAGMA user_version"), "1");
  EXPECT_EQ(RawOne(backup, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(Content(backup), before);
  EXPECT_EQ(RawRows(backup, "SELECT status FROM trials ORDER BY id"), RawRows(kV1, "SELECT status FROM trials ORDER BY id"));
  EXPECT_NE(ReadBytes(path_), bytes_before);

  // The migrated file: version 3, the same content, only the redone attempts relabelled, and a
  // digest of every stream of every trial (none was running).
  EXPECT_EQ(RawOne(path_, "PRAGMA user_version"), "4");
  EXPECT_EQ(RawOne(path_, "SELECT value FROM meta WHERE key = 'schema_version'"), "4");
  // No trial of the old file was counted at the source: the completeness tables are empty.
  EXPECT_EQ(RawOne(path_, "SELECT count(*) FROM stream_completeness"), "0");
  EXPECT_EQ(RawOne(path_, "SELECT count(*) FROM stream_senders"), "0");
  EXPECT_EQ(RawRows(path_, "SELECT count(*) FROM meta WHERE key = 'migrated_1_to_2_utc'"), (std::vector<std::string>{"1"}));
  EXPECT_EQ(RawRows(path_, "SELECT count(*) FROM meta WHERE key = 'migrated_2_to_3_utc'"), (std::vector<std::string>{"1"}));
  EXPECT_EQ(RawOne(path_, "SELECT count(*) FROM stream_digests"), "72");  // 9 trials x (7 streams + arm joints)
  EXPECT_EQ(RawOne(path_, "SELECT count(*) FROM stream_digests d WHERE rows <> (SELECT count(*) FROM "
                          "treadmill_samples t WHERE t.trial_id = d.trial_id) AND stream = 'treadmill_samples'"),
            "0");
  EXPECT_EQ(RawOne(path_, "PRAGMA integrity_check"), "ok");
  EXPECT_TRUE(RawRows(path_, "PRAGMA foreign_key_check").empty());
  auto after = Content(path_);
  auto expected = before;
  after.erase("meta");
  expected.erase("meta");
  EXPECT_EQ(after, expected);
  EXPECT_EQ(RawRows(path_, "SELECT id, status, stop_reason, duration_s FROM trials ORDER BY id"),
            (std::vector<std::string>{"1|superseded|timeout|0.3", "2|completed|timeout|0.3", "3|completed|timeout|0.3",
                                      "4|skipped|NULL|NULL", "5|aborted|operator_abort|0.064",
                                      "6|completed|timeout|0.3", "7|completed|timeout|0.3",
                                      "8|superseded|timeout|0.3", "9|completed|timeout|0.3"}));

  // Through the store: the statuses parse, the data of a superseded attempt are kept.
  OpenOptions ro;
  ro.read_only = true;
  Database db(path_, ro);
  EXPECT_EQ(db.GetTrial(1).status, model::TrialStatus::kSuperseded);
  EXPECT_EQ(db.GetTrial(5).status, model::TrialStatus::kAborted);
  EXPECT_GT(CountSamples(&db, Stream::kMocap, 1), 0);
}

// v3 -> v4: a version-3 file (a new file less what version 4 added, as version 3 wrote it) gets the
// completeness tables after a copy; its trials and digests stay as they were.
TEST_F(MigrationTest, AVersionThreeFileGetsTheCompletenessTablesAfterACopy) {
  { Database db(path_); }  // v1 -> v4
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(
        sqlite3_exec(raw,
                     "DROP TABLE stream_senders; DROP TABLE stream_completeness; "
                     "DELETE FROM meta WHERE key = 'migrated_3_to_4_utc'; "
                     "UPDATE meta SET value = '3' WHERE key = 'schema_version'; PRAGMA user_version = 3;",
                     nullptr, nullptr, nullptr),
        SQLITE_OK);
    sqlite3_close(raw);
  }
  const auto before = Content(path_);
  const auto digests = RawRows(path_, "SELECT * FROM stream_digests ORDER BY trial_id, stream");
  ::testing::internal::CaptureStderr();
  { Database db(path_); }
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(said.find(path_ + ": schema version 3 -> 4"), std::string::npos) << said;
  EXPECT_NE(said.find("none for the 9 trial(s) already there"), std::string::npos) << said;
  EXPECT_EQ(RawOne(path_ + ".v3.bak", "PRAGMA user_version"), "3");
  EXPECT_EQ(
      RawOne(path_ + ".v3.bak", "SELECT count(*) FROM sqlite_schema WHERE name = 'stream_completeness'"),
      "0");
  EXPECT_EQ(RawOne(path_, "PRAGMA user_version"), "4");
  EXPECT_EQ(RawOne(path_, "SELECT count(*) FROM meta WHERE key = 'migrated_3_to_4_utc'"), "1");
  EXPECT_EQ(RawOne(path_, "SELECT count(*) FROM stream_completeness"), "0");
  EXPECT_EQ(Content(path_), before);
  EXPECT_EQ(RawRows(path_, "SELECT * FROM stream_digests ORDER BY trial_id, stream"), digests);
  OpenOptions ro;
  ro.read_only = true;
  Database db(path_, ro);
  EXPECT_TRUE(ReadCompleteness(&db, 2).empty());  // not counted at the source
}

TEST_F(MigrationTest, MigratedAndNewDatabasesHaveTheSameSchema) {
  { Database db(path_); }
  const std::string fresh = dir_.File("fresh.db");
  { Database db(fresh); }
  const std::string objects = "SELECT type, name, tbl_name FROM sqlite_schema ORDER BY type, name";
  EXPECT_EQ(RawRows(path_, objects), RawRows(fresh, objects));
  for (const char* table : {"trials", "trial_overview"}) {
    const std::string info = std::string("SELECT * FROM pragma_table_info('") + table + "')";
    EXPECT_EQ(RawRows(path_, info), RawRows(fresh, info)) << table;
  }
  EXPECT_EQ(RawRows(path_, "SELECT * FROM pragma_index_list('trials') ORDER BY name"),
            RawRows(fresh, "SELECT * FROM pragma_index_list('trials') ORDER BY name"));
  // The view still joins every trial to its session.
  EXPECT_EQ(RawOne(path_, "SELECT count(*) FROM trial_overview"), "9");
  // The new CHECK: 'superseded' is stored, nonsense is refused; foreign keys hold again.
  Database db(path_);
  EXPECT_NO_THROW(db.SupersedeTrial(9, 3, 0));
  EXPECT_EQ(db.GetTrial(9).status, model::TrialStatus::kSuperseded);
  EXPECT_THROW(db.SupersedeTrial(5, 3, 0), Error);  // an operator abort is not superseded
  EXPECT_EQ(InsertSamples(&db, {TreadmillSample{9999, 0, 0.0, 0.0}}).rejected, 1);  // unknown trial
}

TEST_F(MigrationTest, SecondOpenDoesNotMigrateAgain) {
  { Database db(path_); }
  ::testing::internal::CaptureStderr();
  { Database db(path_); }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_FALSE(std::filesystem::exists(path_ + ".v1.bak.2"));
  EXPECT_EQ(RawOne(path_, "PRAGMA user_version"), "4");
}

TEST_F(MigrationTest, ReadOnlyOpenReadsVersionOneAsItIs) {
  const std::string bytes = ReadBytes(path_);
  OpenOptions ro;
  ro.read_only = true;
  {
    Database db(path_, ro);
    EXPECT_EQ(db.GetTrial(1).status, model::TrialStatus::kAborted);  // v1's word for it
    EXPECT_EQ(db.ListTrials(2).size(), 5u);
  }
  EXPECT_EQ(ReadBytes(path_), bytes);
  EXPECT_FALSE(std::filesystem::exists(path_ + ".v1.bak"));
}

TEST_F(MigrationTest, AnExistingBackupIsNeverOverwritten) {
  testing::WriteBytes(path_ + ".v1.bak", "an older copy");
  EXPECT_EQ(BackupPathFor(path_, 1), path_ + ".v1.bak.2");
  ::testing::internal::CaptureStderr();
  { Database db(path_); }
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(said.find(path_ + ".v1.bak.2"), std::string::npos) << said;
  EXPECT_EQ(ReadBytes(path_ + ".v1.bak"), "an older copy");
  EXPECT_EQ(RawOne(path_ + ".v1.bak.2", "PRAGMA user_version"), "1");
}

}  // namespace
}  // namespace slb::store
