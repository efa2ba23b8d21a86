// Issue 22 findings 1-3: a trial's data changed after it was committed is never read as whole. Each
// damage is made behind slbalance's back through SQLite's own API (a raw connection, as another
// tool or a damaged disk would), and every reader of the stream must throw DigestMismatch naming
// the file, the trial and the stream, while an undamaged trial of the same file still reads. The
// oracles: the rows the test wrote (counts, values) and SQLite's own PRAGMA integrity_check and
// quick_check (the index damage passes quick_check, fails integrity_check).
#include "store/digests.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model/study.h"
#include "store/database.h"
#include "store/file_lock.h"
#include "store/sample_io.h"
#include "store/verify.h"
#include "tests/store/test_util.h"

namespace slb::store {
namespace {

using testing::TempDir;

constexpr int kFrames = 750;   // 7.5 s of motion capture at 100 Hz
constexpr int kMarkers = 4;
constexpr int kArmRows = 2000;  // 1 s of two arms at 1 kHz

// Runs `sql` on `path` through a raw connection (nothing of slbalance involved); "" or SQLite's error.
std::string RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string error;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    error = "open failed";
  } else {
    char* message = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) error = message ? message : "error";
    sqlite3_free(message);
  }
  sqlite3_close(db);
  return error;
}

// The first row of the first column of `sql` on `path` as text.
std::string RawQuery(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string out;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW &&
      sqlite3_column_text(st, 0) != nullptr) {
    out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

class DigestsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.File("study.db");
    Database db(path_);
    db.AddParticipant({"P01", 1.74, 73.7, 30.0, "M", ""});
    const int64_t session = db.CreateSession({"P01", "balance_study", "", "0.1.0", "sim", std::nullopt});
    for (int k = 0; k < 2; ++k) {
      TrialSpec spec;
      spec.session_id = session;
      spec.idx = k;
      spec.task = model::Task::kFrontalBow;
      spec.condition = model::Condition::kComp;
      const int64_t trial = db.StartTrial(spec);
      trials_.push_back(trial);
      std::vector<AnySample> rows;
      std::vector<int64_t> marker_ids;
      for (int m = 0; m < kMarkers; ++m) marker_ids.push_back(db.MarkerId("M" + std::to_string(m)));
      for (int f = 0; f < kFrames; ++f) {
        const int64_t utime = 10'000 * f;
        for (int m = 0; m < kMarkers; ++m) {
          rows.push_back(MocapSample{trial, utime, f, marker_ids[m], {0.01 * f, 0.1 * m, 1.0 + k}, false});
        }
        rows.push_back(ForcePlateSample{trial, utime, 0, {1, 2, -700}, {3, 4, 5}, {0.25, 0.0, 0.0}});
      }
      for (int i = 0; i < kArmRows; ++i) {
        ArmStatusSample a{trial, 1000 * (i / 2), i % 2, {}, {}, {}};
        for (int j = 0; j < 7; ++j) a.q_rad[j] = 0.001 * i + 0.1 * j;
        rows.push_back(a);
      }
      ASSERT_EQ(InsertSamples(&db, rows).rejected, 0);
      db.FinishTrial(trial, model::TrialStatus::kCompleted, model::StopReason::kTimeout, 7.5);
    }
  }

  // Every reader of `stream` of `trial` throws DigestMismatch naming the file, trial and stream.
  void ExpectMismatch(Stream stream, int64_t trial, const std::string& expected_words) {
    OpenOptions ro;
    ro.read_only = true;
    Database db(path_, ro);
    auto check = [&](auto read, const char* reader) {
      try {
        read();
        ADD_FAILURE() << reader << " read trial " << trial << " " << StreamTable(stream) << " as whole";
      } catch (const DigestMismatch& e) {
        const std::string what = e.what();
        EXPECT_EQ(e.trial_id(), trial);
        EXPECT_EQ(e.stream(), stream);
        EXPECT_NE(what.find(path_), std::string::npos) << what;
        EXPECT_NE(what.find("trial " + std::to_string(trial) + ", stream " + StreamTable(stream)), std::string::npos)
            << what;
        EXPECT_NE(what.find(expected_words), std::string::npos) << what;
      }
    };
    if (stream == Stream::kMocap) {
      check([&] { ReadMocapFrames(&db, trial); }, "ReadMocapFrames");
      check([&] { ReadMocap(&db, trial); }, "ReadMocap");
    } else if (stream == Stream::kForcePlate) {
      check([&] { ReadForcePlate(&db, trial); }, "ReadForcePlate");
    } else if (stream == Stream::kArmStatus) {
      check([&] { ReadArmStatus(&db, trial); }, "ReadArmStatus");
      check([&] { ReadArmJoints(&db, trial); }, "ReadArmJoints");
    }
    bool listed = false;
    for (const StreamProblem& p : VerifyTrial(&db, trial)) listed = listed || p.stream == stream;
    EXPECT_TRUE(listed) << "VerifyTrial does not list " << StreamTable(stream);
  }

  // The other trial still reads whole.
  void ExpectWhole(int64_t trial) {
    OpenOptions ro;
    ro.read_only = true;
    Database db(path_, ro);
    EXPECT_EQ(ReadMocapFrames(&db, trial).size(), static_cast<std::size_t>(kFrames));
    EXPECT_EQ(ReadForcePlate(&db, trial).size(), static_cast<std::size_t>(kFrames));
    EXPECT_EQ(ReadArmJoints(&db, trial).size(), static_cast<std::size_t>(kArmRows));
    EXPECT_TRUE(VerifyTrial(&db, trial).empty());
  }

  TempDir dir_;
  std::string path_;
  std::vector<int64_t> trials_;
};

TEST_F(DigestsTest, AWholeTrialReadsAndEveryStreamHasItsDigest) {
  ExpectWhole(trials_[0]);
  ExpectWhole(trials_[1]);
  // The committed row counts, by plain SQL.
  EXPECT_EQ(RawQuery(path_, "SELECT rows FROM stream_digests WHERE trial_id = " + std::to_string(trials_[0]) +
                                " AND stream = 'mocap_samples'"),
            std::to_string(kFrames * kMarkers));
  EXPECT_EQ(RawQuery(path_, "SELECT count(*) FROM stream_digests WHERE trial_id = " + std::to_string(trials_[0])),
            std::to_string(kNumStreams + 1));  // + arm_status_joints
}

// Finding 1: one index's entries say another trial (the table rows unchanged). quick_check passes,
// integrity_check does not, and the reader through the index sees 214 of 750 frames, as the
// hostile test found: refused.
TEST_F(DigestsTest, IndexDamageThatQuickCheckMissesIsRefused) {
  const std::string a = std::to_string(trials_[0]), b = std::to_string(trials_[1]);
  // Index and table both move frames >= 214 of trial a to trial b; then, with the index hidden from
  // SQLite (writable_schema), the table rows go back to trial a: the index still says b.
  ASSERT_EQ(RawExec(path_, "UPDATE mocap_samples SET trial_id = " + b + " WHERE trial_id = " + a +
                               " AND utime >= 2140000"),
            "");
  const std::string index_sql = RawQuery(path_, "SELECT sql FROM sqlite_schema WHERE name = 'mocap_samples_by_trial'");
  const std::string root = RawQuery(path_, "SELECT rootpage FROM sqlite_schema WHERE name = 'mocap_samples_by_trial'");
  ASSERT_FALSE(index_sql.empty());
  ASSERT_EQ(RawExec(path_, "PRAGMA writable_schema = ON; DELETE FROM sqlite_schema WHERE name = "
                           "'mocap_samples_by_trial'"),
            "");
  ASSERT_EQ(RawExec(path_, "UPDATE mocap_samples SET trial_id = " + a + " WHERE trial_id = " + b +
                               " AND z = 1.0"),
            "");
  ASSERT_EQ(RawExec(path_, "PRAGMA writable_schema = ON; INSERT INTO sqlite_schema(type, name, tbl_name, rootpage, "
                           "sql) VALUES ('index', 'mocap_samples_by_trial', 'mocap_samples', " +
                               root + ", '" + index_sql + "')"),
            "");
  ASSERT_EQ(RawQuery(path_, "PRAGMA quick_check"), "ok");
  ASSERT_NE(RawQuery(path_, "PRAGMA integrity_check"), "ok");
  ASSERT_EQ(RawQuery(path_, "SELECT count(DISTINCT utime) FROM mocap_samples WHERE trial_id = " + a), "214");
  ExpectMismatch(Stream::kMocap, trials_[0], "856 rows read, 3000 committed");
}

// Finding 3: rows deleted (3 s of mocap and plates of one trial).
TEST_F(DigestsTest, DeletedRowsAreRefused) {
  const std::string a = std::to_string(trials_[0]);
  ASSERT_EQ(RawExec(path_, "DELETE FROM mocap_samples WHERE trial_id = " + a + " AND utime BETWEEN 2000000 AND 4990000"),
            "");
  ExpectMismatch(Stream::kMocap, trials_[0], "1800 rows read, 3000 committed");
  ASSERT_EQ(RawExec(path_, "DELETE FROM force_plate_samples WHERE trial_id = " + a +
                               " AND utime BETWEEN 2000000 AND 4990000"),
            "");
  ExpectMismatch(Stream::kForcePlate, trials_[0], "450 rows read, 750 committed");
  ExpectWhole(trials_[1]);
}

// Finding 3: one joint angle changed in place (the row count kept).
TEST_F(DigestsTest, AChangedValueIsRefused) {
  ASSERT_EQ(RawExec(path_, "UPDATE arm_status_samples SET q3 = q3 + 1e-9 WHERE rowid = (SELECT min(rowid) + 500 FROM "
                           "arm_status_samples WHERE trial_id = " +
                               std::to_string(trials_[0]) + ")"),
            "");
  ExpectMismatch(Stream::kArmStatus, trials_[0], "the 2000 rows read have XXH3-64");
  ExpectWhole(trials_[1]);
}

// Rows of another trial added to a committed one, and a deleted digest row.
TEST_F(DigestsTest, AddedRowsAndAMissingDigestAreRefused) {
  ASSERT_EQ(RawExec(path_, "INSERT INTO force_plate_samples SELECT " + std::to_string(trials_[0]) +
                               ", utime + 1, plate, fx, fy, fz, mx, my, mz, origin_x, origin_y, origin_z FROM "
                               "force_plate_samples WHERE trial_id = " +
                               std::to_string(trials_[1])),
            "");
  ExpectMismatch(Stream::kForcePlate, trials_[0], "1500 rows read, 750 committed");
  ASSERT_EQ(RawExec(path_, "DELETE FROM stream_digests WHERE trial_id = " + std::to_string(trials_[1]) +
                               " AND stream IN ('arm_status_samples', 'arm_status_joints')"),
            "");
  ExpectMismatch(Stream::kArmStatus, trials_[1], "its digest is missing");
}

// Finding 2: damage that keeps the file's size and mtime. Before, the lock file's note made every
// later open skip the check, and the next writer wrote into the damaged file. Now a writer checks
// every time (the structural damage is refused), and a reader that skips quick_check by the note
// still refuses the changed values by their digests.
TEST_F(DigestsTest, DamageThatKeepsTheMtimeIsRefused) {
  { Database db(path_); }  // a writer's close leaves the note
  ASSERT_TRUE(FileFingerprint::FromNote(FileLock::ReadNote(path_ + ".lock")).has_value());
  struct stat before {};
  ASSERT_EQ(::stat(path_.c_str(), &before), 0);
  // A changed value (no structural damage), mtime restored.
  ASSERT_EQ(RawExec(path_, "PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode = DELETE"), "");
  ASSERT_EQ(RawExec(path_, "UPDATE arm_status_samples SET q1 = 2.5 WHERE rowid = (SELECT min(rowid) FROM "
                           "arm_status_samples WHERE trial_id = " +
                               std::to_string(trials_[1]) + "); PRAGMA journal_mode = WAL"),
            "");
  const struct timespec times[2] = {before.st_atim, before.st_mtim};
  ASSERT_EQ(::utimensat(AT_FDCWD, path_.c_str(), times, 0), 0);
  ExpectMismatch(Stream::kArmStatus, trials_[1], "XXH3-64");
  ExpectWhole(trials_[0]);

  // A damaged page header (quick_check fails), size and mtime restored: the writer refuses.
  std::string bytes = testing::ReadBytes(path_);
  const std::int64_t page = std::stoll(RawQuery(path_, "PRAGMA page_size"));
  const std::int64_t root = std::stoll(RawQuery(path_, "SELECT rootpage FROM sqlite_schema WHERE name = 'events'"));
  bytes[static_cast<std::size_t>((root - 1) * page)] = static_cast<char>(0x7f);
  testing::WriteBytes(path_, bytes);
  ASSERT_EQ(::utimensat(AT_FDCWD, path_.c_str(), times, 0), 0);
  try {
    Database db(path_);
    ADD_FAILURE() << "a writer opened a damaged file whose mtime was kept";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
}

// A running trial has no digest yet and reads as it is; the digest is written when it ends.
TEST_F(DigestsTest, ARunningTrialReadsUnverifiedAndIsDigestedWhenItEnds) {
  Database db(path_);
  const Trial done = db.GetTrial(trials_[0]);
  TrialSpec spec = done.spec;
  spec.idx = 5;
  const int64_t trial = db.StartTrial(spec);
  ASSERT_EQ(InsertSamples(&db, {ButtonSample{trial, 0, true}, ButtonSample{trial, 1000, false}}).rejected, 0);
  EXPECT_EQ(ReadButton(&db, trial).size(), 2u);
  EXPECT_TRUE(VerifyTrial(&db, trial).empty());
  db.FinishTrial(trial, model::TrialStatus::kCompleted, model::StopReason::kTimeout, 0.001);
  EXPECT_EQ(ReadButton(&db, trial).size(), 2u);
  // A sample arriving after the end is not part of the committed trial: refused by every reader.
  ASSERT_EQ(InsertSamples(&db, {ButtonSample{trial, 2000, true}}).rejected, 0);
  EXPECT_THROW(ReadButton(&db, trial), DigestMismatch);
}

}  // namespace
}  // namespace slb::store
