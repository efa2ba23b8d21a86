// Tests of analysis/stats/friedman: FACTS.md section 4 values, the unanimous-ranking closed form,
// the tie correction against the textbook (uncentred) formula, and an exact permutation check.
#include "analysis/stats/friedman.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"
#include "tests/analysis_stats/reference_data.h"

namespace slb::analysis {
namespace {

// Textbook form from FACTS: [12/(n k (k+1)) sum R_j^2 - 3 n (k+1)] / [1 - T/(n k (k^2 - 1))].
double TextbookChi2(const std::vector<std::vector<double>>& cols) {
  const double k = cols.size(), n = cols[0].size();
  std::vector<double> rsum(cols.size(), 0.0);
  double ties = 0.0;
  for (size_t i = 0; i < cols[0].size(); ++i) {
    for (size_t j = 0; j < cols.size(); ++j) {
      double less = 0.0, equal = 0.0;
      for (size_t m = 0; m < cols.size(); ++m) {
        less += cols[m][i] < cols[j][i];
        equal += cols[m][i] == cols[j][i];
      }
      rsum[j] += less + (equal + 1.0) / 2.0;  // average rank by counting
      ties += equal * equal - 1.0;  // each of the t members of a tie group adds t^2 - 1: t^3 - t
    }
  }
  double s = 0.0;
  for (double r : rsum) s += r * r;
  return (12.0 / (n * k * (k + 1.0)) * s - 3.0 * n * (k + 1.0)) / (1.0 - ties / (n * k * (k * k - 1.0)));
}

TEST(FriedmanTest, ReferenceData) {
  const FriedmanResult r = Friedman({testing::kC1, testing::kC2, testing::kC3});
  EXPECT_EQ(r.n, 10);
  EXPECT_EQ(r.k, 3);
  EXPECT_EQ(r.df, 2);
  EXPECT_NEAR(r.chi2, 14.6, 1e-12);
  EXPECT_NEAR(r.p, 6.75538775193844e-4, 1e-15);
  EXPECT_NEAR(r.kendall_w, 0.73, 1e-13);
  EXPECT_NEAR(r.rank_sums[0] + r.rank_sums[1] + r.rank_sums[2], 60.0, 1e-12);
}

TEST(FriedmanTest, UnanimousRanking) {
  std::vector<std::vector<double>> cols(3, std::vector<double>(10));
  for (int i = 0; i < 10; ++i) {
    cols[0][i] = i;
    cols[1][i] = i + 0.5 + 0.01 * i;
    cols[2][i] = i + 2.0;
  }
  const FriedmanResult r = Friedman(cols);
  EXPECT_NEAR(r.chi2, 20.0, 1e-12);
  EXPECT_NEAR(r.kendall_w, 1.0, 1e-14);
  EXPECT_NEAR(r.p, std::exp(-10.0), 1e-17);  // chi2_2 survival = exp(-x/2)
}

TEST(FriedmanTest, TieCorrectionMatchesTextbookFormula) {
  const std::vector<std::vector<double>> cols = {
      {1, 2, 3, 3, 5, 1, 2}, {2, 2, 1, 3, 4, 1, 3}, {3, 2, 2, 4, 4, 2, 1}, {1, 5, 2, 3, 1, 0, 3}};
  const FriedmanResult r = Friedman(cols);
  EXPECT_NEAR(r.chi2, TextbookChi2(cols), 1e-12);
  EXPECT_NEAR(r.kendall_w, r.chi2 / (7.0 * 3.0), 1e-15);
  // Chi-square survival with 3 df in closed form: erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2).
  const double x = r.chi2;
  EXPECT_NEAR(r.p, std::erfc(std::sqrt(x / 2)) + std::sqrt(2 * x / std::numbers::pi) * std::exp(-x / 2), 1e-14);
  EXPECT_NEAR(TextbookChi2({testing::kC1, testing::kC2, testing::kC3}), 14.6, 1e-12);
}

TEST(FriedmanTest, StatisticEqualsPermutationInvariantForm) {
  // Permuting rows does not change anything; permuting columns permutes the rank sums only.
  std::vector<std::vector<double>> cols = {testing::kC3, testing::kC1, testing::kC2};
  const FriedmanResult a = Friedman(cols);
  for (auto& c : cols) std::reverse(c.begin(), c.end());
  const FriedmanResult b = Friedman(cols);
  EXPECT_NEAR(a.chi2, 14.6, 1e-12);
  EXPECT_NEAR(b.chi2, 14.6, 1e-12);
  EXPECT_NEAR(a.rank_sums[0], Friedman({testing::kC1, testing::kC2, testing::kC3}).rank_sums[2], 1e-12);
}

TEST(FriedmanTest, AverageRanks) {
  EXPECT_EQ(AverageRanks({3.0, 1.0, 3.0, 2.0}), (std::vector<double>{3.5, 1.0, 3.5, 2.0}));
}

TEST(FriedmanTest, RejectsBadInput) {
  EXPECT_THROW(Friedman({testing::kC1}), Error);
  EXPECT_THROW(Friedman({{1.0}, {2.0}}), Error);
  EXPECT_THROW(Friedman({{1.0, 2.0}, {2.0}}), Error);
  EXPECT_THROW(Friedman({{1.0, 2.0}, {1.0, 2.0}, {1.0, 2.0}}), Error);  // every row all tied
  EXPECT_THROW(Friedman({{1.0, 2.0}, {1.0, std::nan("")}}), Error);
}

}  // namespace
}  // namespace slb::analysis
