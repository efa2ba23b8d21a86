// The Recorder: producers never block, drops are counted, batches commit on time, Flush and
// Close store everything accepted, several producer threads at once.
#include "store/recorder.h"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "common/error.h"
#include "store/database.h"
#include "tests/store/test_util.h"

namespace slb::store {
namespace {

constexpr auto kStatus = static_cast<std::size_t>(Stream::kArmStatus);
constexpr auto kController = static_cast<std::size_t>(Stream::kController);

class RecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = std::make_unique<Database>(dir_.File("rec.db"));
    db_->AddParticipant({"P01", 1.74, 73.7, std::nullopt, std::nullopt, ""});
    const int64_t session =
        db_->CreateSession({"P01", "balance_study", "", "0.1.0", "virtual", std::nullopt});
    TrialSpec spec;
    spec.session_id = session;
    spec.task = "lateral_bow";
    spec.condition = "NoComp";
    trial_ = db_->StartTrial(spec);
  }
  ArmStatusSample Status(int64_t utime, int arm = 0) const {
    ArmStatusSample s;
    s.trial_id = trial_;
    s.utime = utime;
    s.arm = arm;
    s.q_rad[0] = 1e-6 * static_cast<double>(utime);
    return s;
  }
  // Rows visible to another connection (what a reader or a crash would see).
  int64_t StoredRows(Stream stream) {
    OpenOptions ro;
    ro.read_only = true;
    auto reader = OpenDatabase(dir_.File("rec.db"), ro);
    return CountSamples(reader.get(), stream, trial_);
  }

  testing::TempDir dir_;
  std::unique_ptr<Database> db_;
  int64_t trial_{0};
};

TEST_F(RecorderTest, FlushStoresEverythingPushedBefore) {
  Recorder recorder(db_.get());
  for (int i = 0; i < 5000; ++i) ASSERT_TRUE(recorder.Push(Status(i)));
  recorder.Flush();
  EXPECT_EQ(StoredRows(Stream::kArmStatus), 5000);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(recorder.Push(Status(10000 + i)));
  recorder.Flush();
  EXPECT_EQ(StoredRows(Stream::kArmStatus), 5010);
  const auto st = recorder.GetStats();
  EXPECT_EQ(st.accepted[kStatus], 5010);
  EXPECT_EQ(st.written[kStatus], 5010);
  EXPECT_GE(st.commits, 2);
}

TEST_F(RecorderTest, BatchesAreCommittedWithinThePeriodWithoutFlush) {
  RecorderOptions options;
  options.batch_period_ms = 20;
  Recorder recorder(db_.get(), options);
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(recorder.Push(Status(i)));
  // Within a few periods the rows are committed and visible to another connection.
  int64_t seen = 0;
  for (int wait = 0; wait < 100 && seen < 100; ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    seen = StoredRows(Stream::kArmStatus);
  }
  EXPECT_EQ(seen, 100);
}

TEST_F(RecorderTest, BatchesAreCommittedWhenBatchRowsAreWaiting) {
  RecorderOptions options;
  options.batch_period_ms = 60'000;  // never by time in this test
  options.batch_rows = 64;
  Recorder recorder(db_.get(), options);
  for (int i = 0; i < 640; ++i) ASSERT_TRUE(recorder.Push(Status(i)));
  int64_t seen = 0;
  for (int wait = 0; wait < 200 && seen < 640; ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    seen = StoredRows(Stream::kArmStatus);
  }
  EXPECT_EQ(seen, 640);
  EXPECT_LE(recorder.GetStats().largest_batch, 64u);
  EXPECT_GE(recorder.GetStats().commits, 10);
}

TEST_F(RecorderTest, FullQueueDropsAndCountsInsteadOfBlocking) {
  RecorderOptions options;
  options.queue_capacity = 16;
  options.batch_rows = 16;
  Recorder recorder(db_.get(), options);
  constexpr int kPushes = 200'000;
  int accepted = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kPushes; ++i) accepted += recorder.Push(Status(i)) ? 1 : 0;
  const double push_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  recorder.Close();
  const auto st = recorder.GetStats();
  EXPECT_GT(st.dropped[kStatus], 0);
  EXPECT_EQ(st.accepted[kStatus], accepted);
  EXPECT_EQ(st.accepted[kStatus] + st.dropped[kStatus], kPushes);
  EXPECT_EQ(st.written[kStatus], accepted);
  EXPECT_EQ(StoredRows(Stream::kArmStatus), accepted);
  // Never blocked on SQLite: 200k pushes take far less than writing 200k rows would
  // (generous bound for a loaded 2-core machine: 2.5 µs per push).
  EXPECT_LT(push_s, 0.5) << push_s;
}

TEST_F(RecorderTest, SeveralProducersAtOnce) {
  Recorder recorder(db_.get());
  constexpr int kPerThread = 20'000;
  std::vector<std::thread> producers;
  std::array<int, 3> accepted{};
  for (int t = 0; t < 3; ++t) {
    producers.emplace_back([&, t] {
      for (int i = 0; i < kPerThread; ++i) {
        if (t < 2) {
          accepted[static_cast<std::size_t>(t)] += recorder.Push(Status(i, t)) ? 1 : 0;
        } else {
          ControllerSample c;
          c.trial_id = trial_;
          c.utime = i;
          accepted[2] += recorder.Push(c) ? 1 : 0;
        }
      }
    });
  }
  for (auto& p : producers) p.join();
  recorder.Flush();
  const auto st = recorder.GetStats();
  EXPECT_EQ(st.accepted[kStatus], accepted[0] + accepted[1]);
  EXPECT_EQ(st.accepted[kController], accepted[2]);
  EXPECT_EQ(StoredRows(Stream::kArmStatus), accepted[0] + accepted[1]);
  EXPECT_EQ(StoredRows(Stream::kController), accepted[2]);
  EXPECT_EQ(st.accepted[kStatus] + st.dropped[kStatus], 2 * kPerThread);
  // Each producer's samples come back in its own order.
  const auto rows = ReadArmStatus(db_->connection(), trial_);
  std::array<int64_t, 2> last{-1, -1};
  for (const auto& r : rows) {
    EXPECT_GT(r.utime, last[static_cast<std::size_t>(r.arm)]);
    last[static_cast<std::size_t>(r.arm)] = r.utime;
  }
}

TEST_F(RecorderTest, CloseIsIdempotentAndLaterPushesAreDropped) {
  Recorder recorder(db_.get());
  ASSERT_TRUE(recorder.Push(Status(1)));
  recorder.Close();
  recorder.Close();
  EXPECT_FALSE(recorder.Push(Status(2)));
  EXPECT_EQ(recorder.GetStats().dropped[kStatus], 1);
  EXPECT_EQ(StoredRows(Stream::kArmStatus), 1);
}

TEST_F(RecorderTest, RefusesReadOnlyAndMemoryDatabases) {
  OpenOptions ro;
  ro.read_only = true;
  Database reader(dir_.File("rec.db"), ro);
  EXPECT_THROW(Recorder r(&reader), Error);
  Database memory(":memory:");
  EXPECT_THROW(Recorder r(&memory), Error);
}

TEST_F(RecorderTest, WriterFailureIsReportedByFlush) {
  RecorderOptions options;
  options.busy_timeout_ms = 20;
  Recorder recorder(db_.get(), options);
  // Another connection holds the write lock longer than the writer's busy timeout.
  Connection holder(dir_.File("rec.db"), 0x00000002 /* SQLITE_OPEN_READWRITE */);
  holder.Exec("BEGIN IMMEDIATE", "hold the write lock");
  ASSERT_TRUE(recorder.Push(Status(1)));
  try {
    recorder.Flush();
    ADD_FAILURE() << "expected Flush to report the failed batch";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("could not be stored"), std::string::npos) << e.what();
  }
  holder.Exec("ROLLBACK", "release");
  EXPECT_EQ(recorder.GetStats().failed, 1);
}

}  // namespace
}  // namespace slb::store
