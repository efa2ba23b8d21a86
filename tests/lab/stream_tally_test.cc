// StreamTally against counts worked out by hand: the messages a trial's duration implies at the
// nominal rates (comm/channels.h), gaps and their length on the senders' stamps, duplicates, a
// second sender, and what makes a stream not whole.
#include "lab/stream_tally.h"

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

namespace slb::lab {
namespace {

using store::Stream;

constexpr std::int64_t kT0 = 1'000'000'000;  // the belt's start, bus clock (µs)
const comm::MessageOrigin kLab{0x1111222233334444ULL, (std::uint64_t{0x7F000001} << 16) | 50123};
const comm::MessageOrigin kOther{0x5555666677778888ULL, (std::uint64_t{0x7F000001} << 16) | 50999};

const store::StreamCompleteness& Of(const std::vector<store::StreamCompleteness>& all, Stream s) {
  for (const auto& c : all) {
    if (c.stream == s) return c;
  }
  throw std::runtime_error("no such stream");
}

// Every stream of a Comp trial whole for `seconds`: each unit at its nominal rate, stamped on time.
void FeedWhole(StreamTally* t, double seconds, int plates, int arms) {
  const auto n100 = static_cast<int>(seconds * 100), n1k = static_cast<int>(seconds * 1000);
  for (int k = 1; k <= n100; ++k) {
    const std::int64_t u = kT0 + k * 10000;
    EXPECT_EQ(t->Arrived(Stream::kMocap, kLab, 0, u), StreamTally::Verdict::kRecord);
    for (int p = 0; p < plates; ++p) t->Arrived(Stream::kForcePlate, kLab, p, u);
    t->Arrived(Stream::kTreadmill, kLab, 0, u);
    t->Arrived(Stream::kButton, kLab, 0, u);
  }
  for (int k = 1; k <= n1k; ++k) {
    const std::int64_t u = kT0 + k * 1000;
    for (int a = 0; a < arms; ++a) {
      t->Arrived(Stream::kArmStatus, kLab, a, u);
      t->Arrived(Stream::kArmCommand, kOther, a, u);  // the controller: another process
    }
    t->Arrived(Stream::kController, kOther, 0, u);
  }
}

TEST(StreamTally, AWholeCompTrialExpectsDurationTimesRateTimesUnitsAndIsWhole) {
  StreamTally t;
  t.Begin(model::Condition::kComp, 2, 2, kT0);
  FeedWhole(&t, 2.0, 2, 2);
  const auto all = t.Finish(2.0, kT0 + 2'000'000,
                            [&](Stream s) {
                              const std::int64_t arrived[] = {200, 400, 200, 200, 4000, 4000, 2000};
                              return arrived[static_cast<int>(s)];
                            },
                            {});
  // 2 s x 100 Hz; x 2 plates; 2 s x 1 kHz x 2 arms; the controller 2 s x 1 kHz.
  EXPECT_EQ(Of(all, Stream::kMocap).expected, 200);
  EXPECT_EQ(Of(all, Stream::kForcePlate).expected, 400);
  EXPECT_EQ(Of(all, Stream::kArmStatus).expected, 4000);
  EXPECT_EQ(Of(all, Stream::kArmCommand).expected, 4000);
  EXPECT_EQ(Of(all, Stream::kController).expected, 2000);
  for (const auto& c : all) {
    SCOPED_TRACE(store::StreamTable(c.stream));
    EXPECT_EQ(c.arrived, c.expected);
    EXPECT_EQ(c.gaps, 0);
    EXPECT_EQ(c.duplicates, 0);
    EXPECT_EQ(c.missing, "");
    ASSERT_EQ(c.senders.size(), 1u);
    EXPECT_EQ(c.senders[0].messages, c.arrived);
  }
  EXPECT_EQ(Of(all, Stream::kMocap).longest_gap_ms, 10.0);  // one period, from the belt's start
  EXPECT_EQ(Of(all, Stream::kMocap).senders[0].address, "127.0.0.1:50123");
  EXPECT_EQ(store::NotWholeText(all), "");
}

TEST(StreamTally, AHoleInMotionCaptureIsAGapOfItsLengthAndBelowTheFractionNotWhole) {
  StreamTally t;
  t.Begin(model::Condition::kHOnly, 2, 2, kT0);
  int sent = 0;
  for (int k = 1; k <= 200; ++k) {
    if (k > 100 && k <= 130) continue;  // 30 frames lost: from frame 100 to 131 is 310 ms
    t.Arrived(Stream::kMocap, kLab, 0, kT0 + k * 10000);
    ++sent;
  }
  const auto all =
      t.Finish(2.0, kT0 + 2'000'000, [&](Stream s) { return s == Stream::kMocap ? sent : 0; }, {});
  const auto& m = Of(all, Stream::kMocap);
  EXPECT_EQ(m.arrived, 170);
  EXPECT_EQ(m.gaps, 1);
  EXPECT_DOUBLE_EQ(m.longest_gap_ms, 310.0);
  EXPECT_EQ(m.missing,
            "170 of 200 expected messages arrived (85.0 %, below 95 %), a gap of 310 ms (limit 250 ms)");
  // HOnly needs no arm stream: expected 0, nothing said of them; the plates never came at all.
  EXPECT_EQ(Of(all, Stream::kArmStatus).expected, 0);
  EXPECT_EQ(Of(all, Stream::kArmStatus).missing, "");
  EXPECT_NE(Of(all, Stream::kForcePlate).missing.find("0 of 400 expected"), std::string::npos);
  EXPECT_NE(Of(all, Stream::kForcePlate).missing.find("a gap of 2000 ms"), std::string::npos);
}

TEST(StreamTally, ACompTrialWithoutArmCommandsIsNotWhole) {
  StreamTally t;
  t.Begin(model::Condition::kComp, 2, 2, kT0);
  for (int k = 1; k <= 1000; ++k) t.Arrived(Stream::kController, kOther, 0, kT0 + k * 1000);
  const auto all = t.Finish(1.0, kT0 + 1'000'000, [](Stream) { return std::int64_t{0}; }, {});
  EXPECT_EQ(Of(all, Stream::kArmCommand).missing.rfind("0 of 2000 expected messages arrived", 0), 0u)
      << Of(all, Stream::kArmCommand).missing;
  EXPECT_EQ(Of(all, Stream::kController).missing, "1000 accepted message(s) not stored (0 stored)");
}

TEST(StreamTally, ADuplicateIsRefusedAndCountedAndASecondSenderIsNamedWithTheFirst) {
  StreamTally t;
  t.Begin(model::Condition::kHOnly, 2, 2, kT0);
  EXPECT_EQ(t.Arrived(Stream::kForcePlate, kLab, 0, kT0 + 10000), StreamTally::Verdict::kRecord);
  EXPECT_EQ(t.Arrived(Stream::kForcePlate, kLab, 1, kT0 + 10000),
            StreamTally::Verdict::kRecord);  // another plate
  EXPECT_EQ(t.Arrived(Stream::kForcePlate, kLab, 0, kT0 + 10000), StreamTally::Verdict::kDuplicate);
  EXPECT_EQ(t.Arrived(Stream::kForcePlate, kLab, 0, kT0 + 5000),
            StreamTally::Verdict::kDuplicate);  // backwards
  EXPECT_EQ(t.second_sender(), "");
  EXPECT_EQ(t.Arrived(Stream::kForcePlate, kOther, 0, kT0 + 20000), StreamTally::Verdict::kSecondSender);
  EXPECT_EQ(t.second_sender(),
            "SLB_FORCE_PLATE: sender 5555666677778888 at 127.0.0.1:50999 after sender 1111222233334444 at "
            "127.0.0.1:50123");
  t.Refused(Stream::kForcePlate, Refusal::kImplausible);
  const auto all = t.Finish(0.02, kT0 + 20000, [](Stream) { return std::int64_t{2}; }, {});
  const auto& p = Of(all, Stream::kForcePlate);
  EXPECT_EQ(p.arrived, 2);
  EXPECT_EQ(p.duplicates, 2);
  EXPECT_EQ(p.refused_implausible, 1);
  ASSERT_EQ(p.senders.size(), 2u);
  EXPECT_NE(p.missing.find("2 duplicate message(s)"), std::string::npos) << p.missing;
  EXPECT_NE(p.missing.find("2 senders"), std::string::npos) << p.missing;
}

}  // namespace
}  // namespace slb::lab
