// The occlusion rule's building blocks: runs split at invalid samples and time gaps, each run
// filtered on its own (equal to FiltFilt of that run), short runs invalidated, linear brackets.
#include "analysis/metrics/runs.h"

#include <cmath>

#include <gtest/gtest.h>

namespace slb::analysis {
namespace {

std::vector<std::int64_t> Times(int n, std::int64_t step = 10'000) {
  std::vector<std::int64_t> t(n);
  for (int i = 0; i < n; ++i) t[i] = 5'000'000 + i * step;
  return t;
}

TEST(RunsTest, SplitAtInvalidSamplesAndGaps) {
  std::vector<std::int64_t> t = Times(12);
  for (int i = 8; i < 12; ++i) t[i] += 30'000;  // a gap of 4 periods before sample 8
  std::vector<std::uint8_t> valid(12, 1);
  valid[3] = valid[4] = 0;
  const auto runs = ValidRuns(valid, t, 15'000);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0], std::make_pair(0, 3));
  EXPECT_EQ(runs[1], std::make_pair(5, 8));
  EXPECT_EQ(runs[2], std::make_pair(8, 12));
}

TEST(RunsTest, EachRunIsFilteredOnItsOwnAndShortRunsAreDropped) {
  const int n = 60;
  const auto t = Times(n);
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = std::sin(0.3 * i) + 0.01 * i * i;
  std::vector<std::uint8_t> valid(n, 1);
  for (int i = 25; i < 28; ++i) valid[i] = 0;
  valid[29] = 0;  // leaves sample 28 alone: a run of 1 <= pad 3
  const TransferFunction tf = ButterworthLowPass(1, 2.0, 100.0);
  std::vector<double> y = x;
  FilterRuns(tf, PadConvention::kMatlab, ValidRuns(valid, t, 15'000), &y, &valid);
  const std::vector<double> first = FiltFilt(tf, std::vector<double>(x.begin(), x.begin() + 25));
  const std::vector<double> second = FiltFilt(tf, std::vector<double>(x.begin() + 30, x.end()));
  for (int i = 0; i < 25; ++i) EXPECT_NEAR(y[i], first[i], 1e-12) << i;
  for (int i = 30; i < n; ++i) EXPECT_NEAR(y[i], second[i - 30], 1e-12) << i;
  EXPECT_EQ(valid[28], 0);
  EXPECT_EQ(y[28], x[28]);  // untouched, and now invalid
  EXPECT_EQ(valid[24], 1);
  EXPECT_EQ(valid[30], 1);
}

TEST(RunsTest, ConstantStaysConstant) {
  const auto t = Times(40);
  std::vector<double> x(40, 0.917);
  std::vector<std::uint8_t> valid(40, 1);
  FilterRuns(ButterworthLowPass(2, 5.0, 100.0), PadConvention::kScipy, ValidRuns(valid, t, 15'000), &x, &valid);
  for (double v : x) EXPECT_NEAR(v, 0.917, 1e-14);
}

TEST(RunsTest, BracketInterpolatesOnlyAcrossSmallGaps) {
  const std::vector<std::int64_t> times{0, 1000, 2000, 9000, 10000};
  std::size_t cursor = 0, i0 = 0;
  double w = -1.0;
  ASSERT_TRUE(Bracket(times, 1250, 1500, &cursor, &i0, &w));
  EXPECT_EQ(i0, 1u);
  EXPECT_DOUBLE_EQ(w, 0.25);
  ASSERT_TRUE(Bracket(times, 2000, 1500, &cursor, &i0, &w));
  EXPECT_EQ(i0, 2u);
  EXPECT_EQ(w, 0.0);
  EXPECT_FALSE(Bracket(times, 5000, 1500, &cursor, &i0, &w));  // 7 ms apart
  EXPECT_FALSE(Bracket(times, 10001, 1500, &cursor, &i0, &w));
  EXPECT_FALSE(Bracket(times, -1, 1500, &cursor, &i0, &w));
}

}  // namespace
}  // namespace slb::analysis
