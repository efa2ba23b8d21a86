// Issue 22: a trial's counts at the source (completeness.h) are stored with the trial's end and read
// back as written, every field (the 64-bit sender id above 2^63 too); a damaged study's recovery
// copies them with the trial; a count the schema forbids is refused by SQLite's CHECK. The oracles:
// the values the test wrote, and the tables read through SQLite's own API.
#include "store/completeness.h"

#include <sqlite3.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model/study.h"
#include "store/database.h"
#include "store/integrity.h"
#include "tests/store/test_util.h"

namespace slb::store {
namespace {

using testing::TempDir;

std::string RawQuery(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string out;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK) {
    while (sqlite3_step(st) == SQLITE_ROW) {
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const unsigned char* t = sqlite3_column_text(st, c);
        out += (c ? "|" : "") + std::string(t ? reinterpret_cast<const char*>(t) : "NULL");
      }
      out += "\n";
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

std::vector<StreamCompleteness> Counts() {
  StreamCompleteness mocap;
  mocap.stream = Stream::kMocap;
  mocap.expected = 532;
  mocap.arrived = 212;
  mocap.stored = 212;
  mocap.gaps = 3;
  mocap.longest_gap_ms = 2130.5;
  mocap.duplicates = 1;
  mocap.refused_malformed = 2;
  mocap.refused_implausible = 320;
  mocap.refused_foreign = 4;
  mocap.senders = {SenderCount{0xF00DFACE12345678ULL, "127.0.0.1:50123", 212},
                   SenderCount{0x0123456789ABCDEFULL, "10.0.0.2:7667", 9}};
  mocap.missing = "212 of 532 expected messages arrived";
  StreamCompleteness plates;
  plates.stream = Stream::kForcePlate;
  plates.expected = 1064;
  plates.arrived = plates.stored = 1064;
  plates.senders = {SenderCount{0, "", 1064}};
  return {mocap, plates};
}

int64_t OneTrial(Database* db) {
  db->AddParticipant({"P01", 1.74, 73.7, 30.0, "M", ""});
  const int64_t session = db->CreateSession({"P01", "balance_study", "", "0.1.0", "lcm", std::nullopt});
  TrialSpec spec;
  spec.session_id = session;
  return db->StartTrial(spec);
}

TEST(Completeness, WhatTheTrialsEndStoresIsReadBackFieldByField) {
  TempDir dir;
  const std::string path = dir.File("study.db");
  const std::vector<StreamCompleteness> written = Counts();
  int64_t trial = 0;
  {
    Database db(path);
    trial = OneTrial(&db);
    db.FinishTrial(trial, model::TrialStatus::kIncomplete, model::StopReason::kTimeout, 5.32, &written);
  }
  EXPECT_EQ(RawQuery(path,
                     "SELECT stream, expected, arrived, stored, gaps, longest_gap_ms, duplicates, "
                     "refused_malformed, refused_implausible, refused_foreign, senders, missing "
                     "FROM stream_completeness ORDER BY stream"),
            "force_plate_samples|1064|1064|1064|0|0.0|0|0|0|0|1|\n"
            "mocap_samples|532|212|212|3|2130.5|1|2|320|4|2|212 of 532 expected messages arrived\n");
  EXPECT_EQ(
      RawQuery(path,
               "SELECT stream, sender, address, messages FROM stream_senders ORDER BY stream, messages"),
      "force_plate_samples|||1064\n"
      "mocap_samples|0123456789abcdef|10.0.0.2:7667|9\n"
      "mocap_samples|f00dface12345678|127.0.0.1:50123|212\n");
  OpenOptions ro;
  ro.read_only = true;
  Database db(path, ro);
  const std::vector<StreamCompleteness> read = ReadCompleteness(&db, trial);
  ASSERT_EQ(read.size(), 2u);
  const StreamCompleteness& m = read[0];
  EXPECT_EQ(m.stream, Stream::kMocap);
  EXPECT_EQ(m.expected, 532);
  EXPECT_EQ(m.arrived, 212);
  EXPECT_EQ(m.gaps, 3);
  EXPECT_DOUBLE_EQ(m.longest_gap_ms, 2130.5);
  EXPECT_EQ(m.duplicates, 1);
  EXPECT_EQ(m.refused_malformed, 2);
  EXPECT_EQ(m.refused_implausible, 320);
  EXPECT_EQ(m.refused_foreign, 4);
  ASSERT_EQ(m.senders.size(), 2u);
  EXPECT_EQ(m.senders[0].sender_id, 0xF00DFACE12345678ULL);  // most messages first
  EXPECT_EQ(m.senders[0].address, "127.0.0.1:50123");
  EXPECT_EQ(m.senders[1].messages, 9);
  EXPECT_EQ(read[1].stream, Stream::kForcePlate);
  EXPECT_EQ(read[1].senders[0].sender_id, 0u);
  EXPECT_EQ(NotWholeText(read), "mocap_samples: 212 of 532 expected messages arrived");
  EXPECT_TRUE(ReadCompleteness(&db, trial + 1).empty());  // no such trial: not counted
}

TEST(Completeness, ANegativeCountIsRefusedAndTheTrialStaysRunning) {
  TempDir dir;
  Database db(dir.File("study.db"));
  const int64_t trial = OneTrial(&db);
  std::vector<StreamCompleteness> bad = Counts();
  bad[1].arrived = -1;
  EXPECT_THROW(db.FinishTrial(trial, model::TrialStatus::kCompleted, model::StopReason::kTimeout, 1.0, &bad),
               Error);
  EXPECT_EQ(db.GetTrial(trial).status, model::TrialStatus::kRunning);  // one transaction: nothing ended
}

TEST(Completeness, RecoveryCopiesTheCountsWithTheTrial) {
  TempDir dir;
  const std::string path = dir.File("study.db");
  const std::vector<StreamCompleteness> written = Counts();
  {
    Database db(path);
    const int64_t trial = OneTrial(&db);
    db.FinishTrial(trial, model::TrialStatus::kIncomplete, model::StopReason::kTimeout, 5.32, &written);
  }
  const StoreRecovery r = RecoverStore(path, dir.File("sound.db"));
  ASSERT_EQ(r.copied.size(), 1u);
  EXPECT_EQ(RawQuery(dir.File("sound.db"), "SELECT * FROM stream_completeness ORDER BY stream"),
            RawQuery(path, "SELECT * FROM stream_completeness ORDER BY stream"));
  EXPECT_EQ(RawQuery(dir.File("sound.db"), "SELECT * FROM stream_senders ORDER BY stream, sender"),
            RawQuery(path, "SELECT * FROM stream_senders ORDER BY stream, sender"));
  EXPECT_NE(RawQuery(path, "SELECT count(*) FROM stream_senders"), "0\n");
}

}  // namespace
}  // namespace slb::store
