// ClockSync (comm/clock_sync.h) against clocks whose relation is known in closed form: this
// process's clock runs at (1 + 50 ppm) of the runner's and is 2.5 s ahead (issue 23's injected
// offset and drift), exchanges every 100 ms over a minute with one-way delays drawn from 50 µs to
// 500 µs and, one exchange in ten, a 5 ms queue on one way. The offset the estimator gives is
// within its stated uncertainty of the true one at every exchange, and within 1 ms (the alignment
// the recorded streams need) whenever that uncertainty is (the process is live), which it is for
// 95% of the minute; the drift within 10 ppm of 50; four exchanges are needed first; inconsistent
// stamps are refused.
#include "comm/clock_sync.h"

#include "comm/clock_exchange.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace slb::comm {
namespace {

// The runner's clock is the true time t; this process's is L(t) = (1 + k) t + c.
constexpr double kDrift = 50e-6;
constexpr double kShiftUs = 2.5e6;
constexpr double kLiveUncertaintyUs = 1000;  // the alignment the recorded streams need
double Local(double t) { return (1 + kDrift) * t + kShiftUs; }
// runner − local at local time l: t − L(t) with t = (l − c) / (1 + k).
double TrueOffsetAt(double l) {
  const double t = (l - kShiftUs) / (1 + kDrift);
  return t - l;
}

struct SyncRun {
  std::vector<double> errors_us;
  long outside_uncertainty{0}, known{0};
  ClockSync sync;
};

SyncRun Simulate(std::uint32_t seed, double seconds) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> wire(50, 500);
  std::uniform_int_distribution<int> queue(0, 9);
  SyncRun r;
  const double t0 = 3600e6;  // an hour after the runner's boot
  for (double t = t0; t < t0 + seconds * 1e6; t += 100e3) {
    const double there = wire(rng) + (queue(rng) == 0 ? 5000 : 0),
                 back = wire(rng) + (queue(rng) == 1 ? 5000 : 0);
    ClockExchange e;
    e.t1 = std::llround(Local(t));
    e.t2 = std::llround(t + there);
    e.t3 = std::llround(t + there + 20);  // the runner answers 20 µs later
    e.t4 = std::llround(Local(t + there + 20 + back));
    EXPECT_TRUE(r.sync.Add(e));
    if (!r.sync.known()) continue;
    const double error = r.sync.OffsetAt(e.t4) - TrueOffsetAt(static_cast<double>(e.t4));
    if (std::abs(error) > r.sync.uncertainty_us()) ++r.outside_uncertainty;
    ++r.known;
    if (r.sync.uncertainty_us() > kLiveUncertaintyUs) continue;  // too uncertain: the process is not live
    r.errors_us.push_back(std::abs(error));
  }
  return r;
}

TEST(ClockSync, TheOffsetOfAShiftedDriftingClockIsWithinItsUncertaintyAndOneMillisecond) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    SyncRun r = Simulate(seed, 60);
    ASSERT_GT(r.known, 590);
    EXPECT_GT(r.errors_us.size(), 0.95 * 600) << "live (uncertainty within 1 ms) less than 95% of the minute";
    std::sort(r.errors_us.begin(), r.errors_us.end());
    const double max = r.errors_us.back(), p99 = r.errors_us[r.errors_us.size() * 99 / 100];
    std::printf("seed %u: offset error max %.1f us, p99 %.1f us; drift %.2f ppm; uncertainty %.1f us\n", seed,
                max, p99, r.sync.drift_ppm(), r.sync.uncertainty_us());
    EXPECT_EQ(r.outside_uncertainty, 0);
    EXPECT_LT(max, 1000.0);
    // dθ/dl of θ = t − L(t): −k / (1 + k), −49.998 ppm.
    EXPECT_NEAR(r.sync.drift_ppm(), -kDrift / (1 + kDrift) * 1e6, 10.0);
    EXPECT_LT(r.sync.uncertainty_us(), 1000.0);
  }
}

TEST(ClockSync, StampsTranslateBothWays) {
  SyncRun r = Simulate(7, 10);
  ASSERT_TRUE(r.sync.known());
  const std::int64_t local = std::llround(Local(3600e6 + 9.5e6));
  const std::int64_t runner = r.sync.ToRunner(local);
  EXPECT_NEAR(static_cast<double>(runner), 3600e6 + 9.5e6, 1000.0);  // the true time, within 1 ms
  EXPECT_LE(std::llabs(r.sync.FromRunner(runner) - local), 1);
}

TEST(ClockSync, UnknownUntilFourExchangesAndInconsistentStampsRefused) {
  ClockSync s;
  EXPECT_FALSE(s.known());
  EXPECT_TRUE(std::isinf(s.uncertainty_us()));
  EXPECT_EQ(s.ToRunner(1000), 1000);
  EXPECT_FALSE(s.Add({100, 50, 40, 200}));  // answered before it was received
  EXPECT_FALSE(s.Add({100, 50, 60, 90}));   // received before it was sent
  EXPECT_FALSE(s.Add({100, 0, 500, 200}));  // the runner held it longer than the round trip
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(s.Add({1000 * i, 1000 * i + 600, 1000 * i + 610, 1000 * i + 210}));
    EXPECT_FALSE(s.known());
  }
  EXPECT_TRUE(s.Add({3000, 3600, 3610, 3210}));
  ASSERT_TRUE(s.known());
  // θ = ((600) + (610 − 210)) / 2 = 500 µs exactly, δ = 210 − 10 = 200 µs.
  EXPECT_DOUBLE_EQ(s.OffsetAt(3000), 500.0);
  EXPECT_DOUBLE_EQ(s.uncertainty_us(), 100.0);
}

// The exchange on the bus: a request every 100 ms, the runner's answer echoes t1 and adds its two
// stamps, and a client takes only the answers to its own requests.
TEST(ClockExchange, AClientTakesTheAnswersToItsOwnRequestsOnly) {
  ClockClient client, other;
  slb_lcm::clock_sync_t request, answer, foreign;
  ASSERT_TRUE(client.Due(1000000, &request));
  EXPECT_FALSE(client.Due(1000000 + ClockClient::kRequestPeriodUs - 1, &request));
  EXPECT_EQ(request.kind, kClockRequest);
  EXPECT_EQ(request.t1, 1000000);
  ASSERT_TRUE(ClockAnswerTo(request, 5000300, 5000310, &answer));
  EXPECT_FALSE(ClockAnswerTo(answer, 0, 0, &foreign));  // an answer is not answered
  EXPECT_EQ(answer.kind, kClockAnswer);
  EXPECT_EQ(answer.t1, 1000000);
  other.OnMessage(answer, 1000400);  // someone else's answer
  EXPECT_EQ(other.answers(), 0);
  client.OnMessage(request, 1000400);  // a request, not an answer
  EXPECT_EQ(client.answers(), 0);
  client.OnMessage(answer, 1000410);
  EXPECT_EQ(client.answers(), 1);
  for (int i = 1; i < 4; ++i) {
    const std::int64_t t = 1000000 + i * ClockClient::kRequestPeriodUs;
    ASSERT_TRUE(client.Due(t, &request));
    ASSERT_TRUE(ClockAnswerTo(request, t + 4000300, t + 4000310, &answer));
    client.OnMessage(answer, t + 410);
  }
  ASSERT_TRUE(client.sync().known());
  // θ = ((t2 − t1) + (t3 − t4)) / 2 = (4000300 + 3999900) / 2; δ = 410 − 10 = 400 µs.
  EXPECT_DOUBLE_EQ(client.sync().OffsetAt(1300000), 4000100.0);
  EXPECT_DOUBLE_EQ(client.sync().uncertainty_us(), 200.0);
  const nlohmann::json j = ToJson(client, 1300000);
  EXPECT_EQ(j["known"], true);
  EXPECT_EQ(j["exchanges"], 4);
  EXPECT_EQ(ClockWords(client, 1300000),
            "clock offset to the runner +4000100.0 us +/- 200.0 us (drift 0.00 ppm, 4 exchanges)");
}

}  // namespace
}  // namespace slb::comm
