// Tests of analysis/stats/rank_effect_size: the matched-pairs rank-biserial correlation and its
// Fisher-z CI against R effectsize's definition on published data, and the percentile-bootstrap CI
// of Kendall's W against the ideal bootstrap counted exhaustively (a second algorithm).
//
// References:
//  - R's ?wilcox.test example (Hollander & Wolfe 1973, p. 29, depression scale at the first (x)
//    and second (y) visit, n = 9): R gives V = 40, p = 0.03906. Rank-biserial (Kerby 2014):
//    r = (40 - 5) / 45 = 0.7778; effectsize::rank_biserial(x, y, paired = TRUE) computes its CI as
//    tanh(atanh(r) +- qnorm(0.975) sqrt((2n^3 + 3n^2 + n) / 6) / (n (n + 1) / 2)) with n the
//    non-zero differences: [0.2954, 0.9442] (printed by effectsize as 0.78, [0.30, 0.94]).
//  - FACTS.md section 4 reference data, c1 vs c2: V = 4, n = 10 (R, exact): r = (4 - 51) / 55 =
//    -0.8545, the same formula: [-0.9620, -0.5180].
//  - Kendall's W of the first 6 rows of the FACTS.md data: W = 0.6944 (= chi2 / (n (k - 1)),
//    chi2 = 8.333); all 6^6 = 46656 equally likely resamples of its rows give the ideal bootstrap
//    distribution of W, whose 2.5 % and 97.5 % type-7 quantiles are 4/9 and 1 (P(W* <= 0.3611) =
//    0.0114, P(W* <= 4/9) = 0.0422, P(W* < 1) = 0.912: both quantiles lie inside an atom, so a
//    2000-resample bootstrap must land on them).
#include "analysis/stats/rank_effect_size.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/stats/friedman.h"
#include "common/error.h"
#include "common/percentile.h"
#include "tests/analysis_stats/reference_data.h"

namespace slb::analysis {
namespace {

const std::vector<double> kDepressionX = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
const std::vector<double> kDepressionY = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};

TEST(RankEffectSizeTest, RankBiserialOfRsWilcoxonExampleAsEffectsize) {
  const WilcoxonResult w = WilcoxonSignedRank(kDepressionX, kDepressionY);
  ASSERT_DOUBLE_EQ(w.v, 40.0);
  const RankBiserialResult r = MatchedPairsRankBiserial(w);
  EXPECT_EQ(r.n, 9);
  EXPECT_NEAR(r.r, 0.7777777777777778, 1e-12);
  EXPECT_NEAR(r.ci.low, 0.29536312933624226, 1e-9);
  EXPECT_NEAR(r.ci.high, 0.9441559019200815, 1e-9);
  EXPECT_FALSE(r.degenerate);
  // Swapping the conditions mirrors the effect and its interval.
  const RankBiserialResult m = MatchedPairsRankBiserial(WilcoxonSignedRank(kDepressionY, kDepressionX));
  EXPECT_NEAR(m.r, -r.r, 1e-12);
  EXPECT_NEAR(m.ci.low, -r.ci.high, 1e-12);
  EXPECT_NEAR(m.ci.high, -r.ci.low, 1e-12);
}

TEST(RankEffectSizeTest, RankBiserialOfTheFactsReferenceData) {
  const RankBiserialResult r = MatchedPairsRankBiserial(WilcoxonSignedRank(testing::kC1, testing::kC2));
  EXPECT_NEAR(r.r, -0.8545454545454545, 1e-12);
  EXPECT_NEAR(r.ci.low, -0.9619941837206667, 1e-9);
  EXPECT_NEAR(r.ci.high, -0.5179561828249588, 1e-9);
  // A wider level gives a wider interval around the same r.
  const RankBiserialResult wide = MatchedPairsRankBiserial(4.0, 10, 0.99);
  EXPECT_LT(wide.ci.low, r.ci.low);
  EXPECT_GT(wide.ci.high, r.ci.high);
}

TEST(RankEffectSizeTest, EveryDifferenceOfOneSignGivesThePointInterval) {
  const RankBiserialResult r = MatchedPairsRankBiserial(WilcoxonSignedRank({2, 3, 4, 5, 6, 7}, {1, 1, 1, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(r.r, 1.0);
  EXPECT_TRUE(r.degenerate);
  EXPECT_DOUBLE_EQ(r.ci.low, 1.0);
  EXPECT_DOUBLE_EQ(r.ci.high, 1.0);
  EXPECT_THROW(MatchedPairsRankBiserial(0.0, 0), Error);
  EXPECT_THROW(MatchedPairsRankBiserial(3.0, 3, 1.0), Error);
}

std::vector<std::vector<double>> FirstRows(std::size_t n) {
  std::vector<std::vector<double>> columns;
  for (const auto* c : {&testing::kC1, &testing::kC2, &testing::kC3}) columns.emplace_back(c->begin(), c->begin() + n);
  return columns;
}

TEST(RankEffectSizeTest, KendallWBootstrapLandsOnTheIdealBootstrapQuantiles) {
  const auto columns = FirstRows(6);
  EXPECT_NEAR(Friedman(columns).kendall_w, 0.6944444444444444, 1e-12);
  // The ideal bootstrap, every resample of the 6 rows counted once.
  std::vector<double> all;
  std::vector<std::vector<double>> resample(3, std::vector<double>(6));
  for (int code = 0; code < 46656; ++code) {
    int c = code;
    for (std::size_t i = 0; i < 6; ++i, c /= 6) {
      for (std::size_t j = 0; j < 3; ++j) resample[j][i] = columns[j][static_cast<std::size_t>(c % 6)];
    }
    all.push_back(Friedman(resample).kendall_w);
  }
  const double ideal_low = Percentile(all, 0.025), ideal_high = Percentile(all, 0.975);
  EXPECT_NEAR(ideal_low, 4.0 / 9.0, 1e-12);
  EXPECT_NEAR(ideal_high, 1.0, 1e-12);
  const BootstrapInterval b = KendallWBootstrapCi(columns);
  EXPECT_EQ(b.resamples, 2000);
  EXPECT_EQ(b.undefined, 0);
  EXPECT_NEAR(b.ci.low, ideal_low, 1e-12);
  EXPECT_NEAR(b.ci.high, ideal_high, 1e-12);
  // Fixed seed: the same data give the same interval.
  const BootstrapInterval again = KendallWBootstrapCi(columns);
  EXPECT_EQ(again.ci.low, b.ci.low);
  EXPECT_EQ(again.ci.high, b.ci.high);
}

TEST(RankEffectSizeTest, KendallWBootstrapOfTheWholeReferenceDataBracketsW) {
  const auto columns = FirstRows(10);
  const double w = Friedman(columns).kendall_w;  // 0.73 (FACTS.md)
  const BootstrapInterval b = KendallWBootstrapCi(columns);
  EXPECT_LT(b.ci.low, w);
  EXPECT_GE(b.ci.high, w);
  EXPECT_GE(b.ci.low, 0.0);
  EXPECT_LE(b.ci.high, 1.0);
  BootstrapOptions few;
  few.resamples = 10;
  EXPECT_THROW(KendallWBootstrapCi(columns, few), Error);
  // Rows all tied in every resample: no W anywhere.
  EXPECT_THROW(KendallWBootstrapCi({{1, 1}, {1, 1}}), Error);
}

}  // namespace
}  // namespace slb::analysis
